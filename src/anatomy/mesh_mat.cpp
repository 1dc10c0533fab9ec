// MAT files (MATLAB v5/v6/v7; v7.3, HDF5, is refused) through matio (Debian's libmatio): a
// face-vertex struct to vertices and 0-based triangles. matio stays in this file (STYLE: heavy
// third-party headers only in .cpp files).
//
// matio is C code that trusts much of what a file announces. Before it sees a file, the header
// and (v5) the chain of top-level elements are checked here, and before it reads a variable's
// data, the sizes its header announces; what is left is fuzzed (tests/fuzz/mesh_fuzz.cpp,
// mode 3).

#include "mesh_mat.h"

#include <fcntl.h>
#include <matio.h>
#include <strings.h>
#include <sys/mman.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <utility>
#include <vector>

namespace ctr::anatomy::detail {

namespace {

// Limits that keep a malformed file from making matio allocate without bound.
constexpr std::uint64_t kMaxRows = 10'000'000;           // faces or vertices
constexpr std::uint64_t kMaxStructBytes = 512ull << 20;  // the struct's data in memory
constexpr std::uint64_t kMaxElements = 100'000;          // top-level variables (v5)
constexpr int kMaxDepth = 32;                            // structs and cells inside the struct
constexpr std::size_t kMaxListed = 20;                   // variables named in a message

[[noreturn]] void fail(const std::string& path, const std::string& reason) {
  throw std::runtime_error(path + ": " + reason);
}

// matio logs through one process-wide function (its default one aborts on errors) and routes
// HDF5's error stack to it. Every matio call here runs under this mutex with captureLog
// installed, so the message of a failed call is this load's own.
std::mutex& matioMutex() {
  static std::mutex m;
  return m;
}
std::string& matioLog() {
  static std::string log;
  return log;
}
void captureLog(int level, char* message) {
  if ((level & (MATIO_LOG_LEVEL_CRITICAL | MATIO_LOG_LEVEL_ERROR)) == 0 || message == nullptr)
    return;
  std::string& log = matioLog();
  if (!log.empty()) return;  // the first message of a failure names its cause
  std::string m = message;
  // HDF5's error stack arrives as "HDF5 error #000 in H5Fopen()\n file : ...\n major: ...\n
  // minor: Unable to open file": keep the function and the minor message.
  const auto in = m.find(" in ");
  const auto minor = m.find("minor: ");
  if (m.rfind("HDF5 error", 0) == 0 && in != std::string::npos && minor != std::string::npos) {
    const auto end = m.find('\n', in);
    m = "HDF5 " + m.substr(in + 4, end == std::string::npos ? std::string::npos : end - in - 4) +
        ": " + m.substr(minor + 7);
  }
  for (char c : m) {
    if (log.size() >= 200) break;
    log += c == '\n' ? ' ' : c;
  }
}
std::string matioSays() {
  return matioLog().empty() ? std::string() : " (matio: " + matioLog() + ")";
}

struct MatFile {
  mat_t* mat = nullptr;
  ~MatFile() {
    if (mat != nullptr) Mat_Close(mat);
  }
};
struct MatVar {
  matvar_t* var = nullptr;
  MatVar() = default;
  explicit MatVar(matvar_t* v) : var(v) {}
  MatVar(MatVar&& o) noexcept : var(o.var) { o.var = nullptr; }
  MatVar& operator=(MatVar&&) = delete;
  ~MatVar() {
    if (var != nullptr) Mat_VarFree(var);
  }
};

std::uint32_t u32(const unsigned char* p, bool big_endian) {
  return big_endian ? (std::uint32_t{p[0]} << 24 | std::uint32_t{p[1]} << 16 |
                       std::uint32_t{p[2]} << 8 | p[3])
                    : (std::uint32_t{p[3]} << 24 | std::uint32_t{p[2]} << 16 |
                       std::uint32_t{p[1]} << 8 | p[0]);
}

std::string startOf(const unsigned char* p, std::size_t n) {
  std::string s;
  for (std::size_t i = 0; i < n && i < 12; ++i) {
    if (p[i] == '\n' || p[i] == '\r') break;
    if (p[i] < 0x20 || p[i] > 0x7e) return {};
    s += static_cast<char>(p[i]);
  }
  return s.empty() ? s : " (it starts with \"" + s + "\")";
}

std::uint64_t mulSat(std::uint64_t a, std::uint64_t b) {
  if (a != 0 && b > std::numeric_limits<std::uint64_t>::max() / a)
    return std::numeric_limits<std::uint64_t>::max();
  return a * b;
}
std::uint64_t addSat(std::uint64_t a, std::uint64_t b) {
  return b > std::numeric_limits<std::uint64_t>::max() - a
             ? std::numeric_limits<std::uint64_t>::max()
             : a + b;
}

// One v5 variable checked the way matio reads it. matio trusts the sizes inside a variable: a
// struct field announcing 1 GB made Mat_VarReadNextInfo allocate 2 GB and crash (found by the
// mesh fuzzer: tests/fuzz/regressions/mesh/mat_field_size). Here every sub-element lies inside
// its parent, dimensions and field counts fit the bytes that hold them, numeric data holds
// what the dimensions announce, and nesting is bounded.
class V5Check {
 public:
  V5Check(const std::string& path, bool big, std::uint64_t at) : path_(path), big_(big), at_(at) {}

  // The body of a miMATRIX element (after its tag), n bytes at p.
  void matrix(const unsigned char* p, std::uint64_t n, int depth) const {
    if (n == 0) return;  // an empty matrix (unset struct field)
    if (depth > kMaxDepth) bad("structs or cells nested deeper than " + std::to_string(kMaxDepth));
    const Elem flags = element(p, n, 0, "array flags");
    if (flags.type != 6 || flags.bytes != 8) bad("array flags are not 8 bytes of uint32");
    const std::uint32_t f = u32(flags.data, big_);
    const unsigned cls = f & 0xff;
    const bool complex = (f & 0x0800) != 0;
    const Elem dims = element(p, n, flags.next, "dimensions");
    if (dims.type != 5 || dims.bytes % 4 != 0 || dims.bytes < 8 || dims.bytes > 4 * 32)
      bad("dimensions are not 2..32 int32 values");
    std::uint64_t numel = 1;
    std::vector<std::uint64_t> d;
    for (std::uint64_t k = 0; k < dims.bytes; k += 4) {
      const auto x = static_cast<std::int32_t>(u32(dims.data + k, big_));
      if (x < 0) bad("a negative dimension");
      d.push_back(static_cast<std::uint64_t>(x));
      numel = mulSat(numel, static_cast<std::uint64_t>(x));
    }
    const Elem name = element(p, n, dims.next, "name");
    if (name.type != 1) bad("the name is not int8 text");
    std::uint64_t off = name.next;
    switch (cls) {
      case 1:  // cell: numel matrices
        children(p, n, off, numel, depth);
        return;
      case 2:    // struct
      case 3: {  // object: a class name, then as a struct
        if (cls == 3) {
          const Elem cname = element(p, n, off, "class name");
          if (cname.type != 1) bad("the class name is not int8 text");
          off = cname.next;
        }
        const Elem len = element(p, n, off, "field name length");
        if (len.type != 5 || len.bytes != 4) bad("the field name length is not one int32");
        const auto l = static_cast<std::int32_t>(u32(len.data, big_));
        const Elem names = element(p, n, len.next, "field names");
        if (names.type != 1 || l <= 0 || l > 4096 || names.bytes % static_cast<std::uint64_t>(l))
          bad("field names do not fit their length " + std::to_string(l));
        children(p, n, names.next, mulSat(numel, names.bytes / static_cast<std::uint64_t>(l)),
                 depth);
        return;
      }
      case 4:  // char
      case 6:
      case 7:
      case 8:
      case 9:
      case 10:
      case 11:  // numeric
      case 12:
      case 13:
      case 14:
      case 15: {
        const Elem re = element(p, n, off, "data");
        holds(re, numel);
        if (complex) holds(element(p, n, re.next, "imaginary data"), numel);
        return;
      }
      case 5: {  // sparse: ir, jc, data; jc holds columns + 1 entries
        const Elem ir = element(p, n, off, "sparse rows");
        const Elem jc = element(p, n, ir.next, "sparse columns");
        if (d.size() != 2 || jc.bytes / 4 < d[1] + 1)
          bad("sparse columns do not fit the dimensions");
        const Elem re = element(p, n, jc.next, "sparse data");
        if (complex) element(p, n, re.next, "sparse imaginary data");
        return;
      }
      case 16:  // function handle: matrices
        while (off + 8 <= n) {
          const Elem e = element(p, n, off, "function handle");
          if (e.type != 14) bad("a function handle holds a non-matrix element");
          matrix(e.data, e.bytes, depth + 1);
          off = e.next;
        }
        return;
      case 17:  // opaque (MATLAB objects such as string): contained, not read here
        return;
      default:
        bad("unknown class " + std::to_string(cls));
    }
  }

 private:
  struct Elem {
    std::uint32_t type = 0;
    std::uint64_t bytes = 0;
    const unsigned char* data = nullptr;
    std::uint64_t next = 0;  // offset after the element and its padding
  };

  [[noreturn]] void bad(const std::string& why) const {
    fail(path_, "damaged MAT variable at byte " + std::to_string(at_) + ": " + why);
  }

  Elem element(const unsigned char* p, std::uint64_t n, std::uint64_t off, const char* what) const {
    if (off > n || n - off < 8) bad(std::string(what) + " missing (the variable ends)");
    Elem e;
    e.type = u32(p + off, big_);
    if ((e.type >> 16) != 0) {  // small element: type and size in 4 bytes, data in the next 4
      e.bytes = e.type >> 16;
      e.type &= 0xffff;
      if (e.bytes > 4)
        bad(std::string(what) + ": a small element of " + std::to_string(e.bytes) + " bytes");
      e.data = p + off + 4;
      e.next = off + 8;
      return e;
    }
    e.bytes = u32(p + off + 4, big_);
    if (e.bytes > n - off - 8) {
      bad(std::string(what) + " announces " + std::to_string(e.bytes) + " bytes, " +
          std::to_string(n - off - 8) + " remain");
    }
    e.data = p + off + 8;
    const std::uint64_t padded = e.type == 14 ? e.bytes : (e.bytes + 7) / 8 * 8;
    e.next = std::min(n, off + 8 + padded);
    return e;
  }

  // count matrices from off: each takes at least an 8-byte tag.
  void children(const unsigned char* p, std::uint64_t n, std::uint64_t off, std::uint64_t count,
                int depth) const {
    if (count > (n - std::min(n, off)) / 8) {
      bad("announces " + std::to_string(count) + " elements or fields, its " +
          std::to_string(n - std::min(n, off)) + " bytes hold at most " +
          std::to_string((n - std::min(n, off)) / 8));
    }
    for (std::uint64_t i = 0; i < count; ++i) {
      const Elem e = element(p, n, off, "element");
      if (e.type != 14) bad("an element of a cell or struct is not a matrix");
      matrix(e.data, e.bytes, depth + 1);
      off = e.next;
    }
  }

  // Numeric data of numel values: a known storage type and enough bytes.
  void holds(const Elem& e, std::uint64_t numel) const {
    std::uint64_t size = 0;
    switch (e.type) {
      case 1:
      case 2:
      case 16:
        size = 1;
        break;  // int8, uint8, utf8 (one byte at least)
      case 3:
      case 4:
      case 17:
        size = 2;
        break;  // int16, uint16, utf16
      case 5:
      case 6:
      case 7:
      case 18:
        size = 4;
        break;  // int32, uint32, single, utf32
      case 9:
      case 12:
      case 13:
        size = 8;
        break;  // double, int64, uint64
      default:
        bad("data of unknown type " + std::to_string(e.type));
    }
    if (e.type != 16 && mulSat(numel, size) > e.bytes) {
      bad("data holds " + std::to_string(e.bytes) + " bytes for " + std::to_string(numel) +
          " values");
    }
  }

  const std::string& path_;
  bool big_;
  std::uint64_t at_;
};

// A compressed variable inflated (at most kMaxInflated bytes).
constexpr std::uint64_t kMaxInflated = 1ull << 30;
std::vector<unsigned char> inflateVariable(const std::string& path, const unsigned char* p,
                                           std::uint64_t n, std::uint64_t at) {
  std::vector<unsigned char> out;
  z_stream z{};
  if (inflateInit(&z) != Z_OK) fail(path, "zlib: inflateInit failed");
  z.next_in = const_cast<unsigned char*>(p);
  std::uint64_t left = n;
  int rc = Z_OK;
  unsigned char buf[1 << 16];
  while (rc != Z_STREAM_END) {
    if (z.avail_in == 0 && left > 0) {
      z.avail_in = static_cast<uInt>(std::min<std::uint64_t>(left, 1u << 30));
      left -= z.avail_in;
    }
    z.next_out = buf;
    z.avail_out = sizeof buf;
    rc = inflate(&z, Z_NO_FLUSH);
    if (rc != Z_OK && rc != Z_STREAM_END) {
      inflateEnd(&z);
      fail(path, "damaged compressed MAT variable at byte " + std::to_string(at) +
                     " (zlib: " + (z.msg != nullptr ? z.msg : "stream ends early") + ")");
    }
    out.insert(out.end(), buf, buf + (sizeof buf - z.avail_out));
    if (out.size() > kMaxInflated) {
      inflateEnd(&z);
      fail(path, "compressed MAT variable at byte " + std::to_string(at) +
                     " inflates to more than " + std::to_string(kMaxInflated >> 20) + " MiB");
    }
  }
  inflateEnd(&z);
  return out;
}

// The 128-byte header (116 bytes of text, 8 of subsystem offset, version, endian indicator)
// and, for v5, every top-level element tag: a type miMATRIX (14) or miCOMPRESSED (15) and a
// byte count that the file holds. Refuses v4 files (no header: matio would guess), other files
// and truncated ones before matio opens them.
void checkMatFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open");
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::uint64_t>(in.tellg());
  in.seekg(0);
  unsigned char h[128] = {};
  in.read(reinterpret_cast<char*>(h), 128);
  const auto got = static_cast<std::size_t>(in.gcount());
  const std::string what = "not a MATLAB v5 MAT file";
  if (size < 128) {
    fail(path, what + ": " + std::to_string(size) +
                   " bytes, shorter than the 128-byte MAT-file header" + startOf(h, got));
  }
  const bool little = h[126] == 'I' && h[127] == 'M';
  const bool big = h[126] == 'M' && h[127] == 'I';
  if (!little && !big) {
    fail(path,
         what + ": no endian indicator at byte 126 (MAT v4 files are not read)" + startOf(h, got));
  }
  const unsigned version =
      big ? (unsigned{h[124]} << 8 | h[125]) : (unsigned{h[125]} << 8 | h[124]);
  if (version == 0x0200) {  // v7.3: an HDF5 file after a 512-byte user block
    // Refused: the HDF5 library hangs on some damaged files (H5HG_read, found by the mesh
    // fuzzer in five minutes) and no check of ours can stand in front of it, so a v7.3 file
    // could freeze the program that loads a scene (docs/anatomy.md).
    fail(path,
         "MAT v7.3 (HDF5) files are not read (HDF5 hangs on some damaged files); re-save it "
         "as v7 in MATLAB: save('FILE.mat', 'FV', '-v7')");
  }
  if (version != 0x0100) {
    char hex[8];
    std::snprintf(hex, sizeof hex, "%04x", version);
    fail(path, what + ": header version 0x" + std::string(hex) + " (expected 0x0100, v5/v6/v7)");
  }
  // Every variable, as matio will read it (the file mapped, compressed ones inflated).
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) fail(path, "cannot open");
  void* map = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
  ::close(fd);
  if (map == MAP_FAILED) fail(path, "cannot map the file");
  struct Unmap {
    void* p;
    std::uint64_t n;
    ~Unmap() { ::munmap(p, n); }
  } unmap{map, size};
  const auto* bytes_at = static_cast<const unsigned char*>(map);
  std::uint64_t pos = 128;
  std::uint64_t count = 0;
  while (size - pos >= 8) {  // fewer trailing bytes: padding (matio ignores them too)
    const unsigned char* tag = bytes_at + pos;
    const std::uint32_t type = u32(tag, big);
    const std::uint64_t bytes = u32(tag + 4, big);
    if (type != 14 && type != 15) {
      fail(path, "MAT v5 element at byte " + std::to_string(pos) + " has data type " +
                     std::to_string(type) + " (expected 14, a matrix, or 15, compressed)");
    }
    if (bytes > size - pos - 8) {
      fail(path, "truncated MAT file: the element at byte " + std::to_string(pos) + " announces " +
                     std::to_string(bytes) + " bytes, " + std::to_string(size - pos - 8) +
                     " follow");
    }
    if (++count > kMaxElements)
      fail(path, "more than " + std::to_string(kMaxElements) + " variables");
    const V5Check check(path, big, pos);
    if (type == 14) {
      check.matrix(tag + 8, bytes, 0);
    } else {
      const std::vector<unsigned char> z = inflateVariable(path, tag + 8, bytes, pos);
      if (z.size() < 8 || u32(z.data(), big) != 14 || u32(z.data() + 4, big) > z.size() - 8)
        fail(path, "damaged compressed MAT variable at byte " + std::to_string(pos) +
                       ": it does not hold one matrix");
      check.matrix(z.data() + 8, u32(z.data() + 4, big), 0);
    }
    pos += 8 + bytes;
  }
  if (count == 0) fail(path, "MAT file holds no variables");
}

std::uint64_t numel(const matvar_t* v) {
  if (v->dims == nullptr || v->rank <= 0) return 0;
  std::uint64_t n = 1;
  for (int k = 0; k < v->rank; ++k) n = mulSat(n, v->dims[k]);
  return n;
}

std::string dimsText(const matvar_t* v) {
  if (v->dims == nullptr || v->rank <= 0) return "0x0";
  std::string s;
  for (int k = 0; k < v->rank && k < 8; ++k) s += (k ? "x" : "") + std::to_string(v->dims[k]);
  return v->rank > 8 ? s + "x..." : s;
}

const char* className(const matvar_t* v) {
  if (v->isLogical) return "logical";
  switch (v->class_type) {
    case MAT_C_CELL:
      return "cell";
    case MAT_C_STRUCT:
      return "struct";
    case MAT_C_OBJECT:
      return "object";
    case MAT_C_CHAR:
      return "char";
    case MAT_C_SPARSE:
      return "sparse";
    case MAT_C_DOUBLE:
      return "double";
    case MAT_C_SINGLE:
      return "single";
    case MAT_C_INT8:
      return "int8";
    case MAT_C_UINT8:
      return "uint8";
    case MAT_C_INT16:
      return "int16";
    case MAT_C_UINT16:
      return "uint16";
    case MAT_C_INT32:
      return "int32";
    case MAT_C_UINT32:
      return "uint32";
    case MAT_C_INT64:
      return "int64";
    case MAT_C_UINT64:
      return "uint64";
    case MAT_C_FUNCTION:
      return "function handle";
    case MAT_C_OPAQUE:
      return "opaque";
    default:
      return "empty";
  }
}

std::string describe(const matvar_t* v) {
  return dimsText(v) + (v->isComplex ? " complex " : " ") + className(v);
}

// Bytes matio will allocate for the variable's data (saturating); false when nested deeper
// than kMaxDepth.
bool dataBytes(const matvar_t* v, int depth, std::uint64_t& total) {
  if (v == nullptr) return true;
  if (depth > kMaxDepth) return false;
  const std::uint64_t n = numel(v);
  if (v->class_type == MAT_C_STRUCT || v->class_type == MAT_C_CELL) {
    const std::uint64_t per =
        v->class_type == MAT_C_STRUCT ? Mat_VarGetNumberOfFields(const_cast<matvar_t*>(v)) : 1;
    const std::uint64_t children = mulSat(n, per);
    total = addSat(total, mulSat(children, sizeof(matvar_t*)));
    if (v->data == nullptr || total > kMaxStructBytes) return true;
    auto* const* kids = static_cast<matvar_t* const*>(v->data);
    for (std::uint64_t i = 0; i < children && total <= kMaxStructBytes; ++i) {
      if (!dataBytes(kids[i], depth + 1, total)) return false;
    }
    return true;
  }
  if (v->class_type == MAT_C_SPARSE) return true;  // stored entries only: bounded by the file
  const std::uint64_t elem = Mat_SizeOfClass(v->class_type) * (v->isComplex ? 2u : 1u);
  total = addSat(total, mulSat(n, elem));
  return true;
}

bool isNumeric(const matvar_t* v) {
  return v->class_type >= MAT_C_DOUBLE && v->class_type <= MAT_C_UINT64;
}

// The field named `want` (exact, else the only one equal ignoring case); -1 if none, -2 if
// several differ from it only by case (their names in *loose).
int findField(const matvar_t* s, const char* want, std::string* loose = nullptr) {
  const unsigned n = Mat_VarGetNumberOfFields(const_cast<matvar_t*>(s));
  char* const* names = Mat_VarGetStructFieldnames(s);
  if (names == nullptr) return -1;
  std::vector<int> matches;
  for (unsigned i = 0; i < n; ++i) {
    if (names[i] == nullptr) continue;
    if (std::strcmp(names[i], want) == 0) return static_cast<int>(i);
    if (strcasecmp(names[i], want) == 0) matches.push_back(static_cast<int>(i));
  }
  if (matches.size() > 1) {
    for (int i : matches) {
      if (loose != nullptr) *loose += (loose->empty() ? "" : ", ") + std::string(names[i]);
    }
    return -2;
  }
  return matches.empty() ? -1 : matches.front();
}

std::string number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

bool isFaceVertex(const matvar_t* v) {
  if (v->class_type != MAT_C_STRUCT) return false;
  return findField(v, "faces") >= 0 && findField(v, "vertices") >= 0;
}

// Element i of a numeric variable's data as a double.
double element(const matvar_t* v, std::size_t i) {
  const void* d = v->data;
  switch (v->class_type) {
    case MAT_C_DOUBLE:
      return static_cast<const double*>(d)[i];
    case MAT_C_SINGLE:
      return static_cast<const float*>(d)[i];
    case MAT_C_INT8:
      return static_cast<const std::int8_t*>(d)[i];
    case MAT_C_UINT8:
      return static_cast<const std::uint8_t*>(d)[i];
    case MAT_C_INT16:
      return static_cast<const std::int16_t*>(d)[i];
    case MAT_C_UINT16:
      return static_cast<const std::uint16_t*>(d)[i];
    case MAT_C_INT32:
      return static_cast<const std::int32_t*>(d)[i];
    case MAT_C_UINT32:
      return static_cast<const std::uint32_t*>(d)[i];
    case MAT_C_INT64:
      return static_cast<double>(static_cast<const std::int64_t*>(d)[i]);
    case MAT_C_UINT64:
      return static_cast<double>(static_cast<const std::uint64_t*>(d)[i]);
    default:
      return std::nan("");
  }
}

// A K x 3 real numeric field of the struct, data read; K returned.
std::size_t checkField(const std::string& path, const std::string& name, const matvar_t* f,
                       const char* row) {
  if (f == nullptr) fail(path, name + " is missing");
  if (!isNumeric(f) || f->isLogical || f->isComplex) {
    fail(path, name + " is " + describe(f) + ", expected a real numeric K x 3 matrix");
  }
  if (numel(f) == 0) fail(path, name + " is empty (" + describe(f) + ")");
  if (f->rank != 2 || f->dims == nullptr || f->dims[1] != 3) {
    const bool transposed = f->rank == 2 && f->dims != nullptr && f->dims[0] == 3;
    fail(path, name + " is " + describe(f) + ", expected K x 3 (one row per " + row + ")" +
                   (transposed ? "; transpose it" : ""));
  }
  const std::uint64_t rows = f->dims[0];
  if (rows > kMaxRows) {
    fail(path,
         name + " has " + std::to_string(rows) + " rows, more than " + std::to_string(kMaxRows));
  }
  if (f->data == nullptr) fail(path, name + ": no data" + matioSays());
  return static_cast<std::size_t>(rows);
}

}  // namespace

FaceVertex readMatFaceVertex(const std::string& path, const std::string& variable) {
  checkMatFile(path);
  const std::lock_guard<std::mutex> lock(matioMutex());
  matioLog().clear();
  Mat_LogInitFunc("ctrguide", &captureLog);  // per call: HDF5's error hook is per thread

  MatFile file;
  file.mat = Mat_Open(path.c_str(), MAT_ACC_RDONLY);
  if (file.mat == nullptr) fail(path, "cannot read MAT file" + matioSays());
  const mat_ft version = Mat_GetVersion(file.mat);
  if (version != MAT_FT_MAT5) fail(path, "not a MATLAB v5 MAT file (MAT v4 files are not read)");
  const std::uint64_t file_size = [&] {
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    return static_cast<std::uint64_t>(in.tellg());
  }();

  // Every variable's header (no data): names for messages, candidates without a name.
  std::vector<std::string> listed;
  std::vector<std::string> candidates;
  MatVar info;
  std::uint64_t seen = 0;
  while (matvar_t* v = Mat_VarReadNextInfo(file.mat)) {
    MatVar var(v);
    const std::string name = v->name != nullptr ? v->name : "";
    if (++seen > kMaxElements)
      fail(path, "more than " + std::to_string(kMaxElements) + " variables");
    if (listed.size() < kMaxListed) listed.push_back(name + " (" + describe(v) + ")");
    if (isFaceVertex(v)) candidates.push_back(name);
    if (info.var == nullptr && (variable.empty() ? isFaceVertex(v) : name == variable))
      std::swap(info.var, var.var);
  }
  std::string present;
  for (const std::string& s : listed) present += (present.empty() ? "" : ", ") + s;
  if (seen > listed.size()) present += ", ... (" + std::to_string(seen) + " in all)";
  if (seen == 0) {
    fail(path, matioLog().empty() ? std::string("MAT file holds no variables")
                                  : "cannot read MAT file" + matioSays());
  }

  std::string name = variable;
  if (variable.empty()) {
    if (candidates.size() != 1) {
      std::string c;
      for (const std::string& s : candidates) c += (c.empty() ? "" : ", ") + s;
      fail(path, "a .mat file needs variable: NAME (" +
                     (candidates.empty()
                          ? "no struct with faces and vertices fields; the file holds " + present
                          : std::to_string(candidates.size()) +
                                " structs have faces and vertices fields: " + c) +
                     ")");
    }
    name = candidates.front();
  }
  if (info.var == nullptr)
    fail(path, "no variable '" + variable + "' (the file holds " + present + ")" + matioSays());
  const matvar_t* iv = info.var;
  if (iv->class_type != MAT_C_STRUCT) {
    fail(path, name + " is " + describe(iv) +
                   ", expected a struct with fields faces and vertices (MATLAB's patch form)");
  }
  if (numel(iv) != 1) fail(path, name + " is a " + describe(iv) + " array, expected a 1x1 struct");
  for (const char* want : {"faces", "vertices"}) {
    std::string ambiguity;
    const int k = findField(iv, want, &ambiguity);
    if (k == -2) fail(path, name + " has fields " + ambiguity + ": which is " + want + "?");
    if (k < 0) {
      std::string fields;
      char* const* names = Mat_VarGetStructFieldnames(iv);
      const unsigned n = Mat_VarGetNumberOfFields(const_cast<matvar_t*>(iv));
      for (unsigned i = 0; names != nullptr && i < n && i < kMaxListed; ++i)
        fields += std::string(fields.empty() ? "" : ", ") + (names[i] ? names[i] : "");
      fail(path, name + " has no field " + want +
                     " (its fields: " + (fields.empty() ? std::string("none") : fields) + ")");
    }
  }
  std::uint64_t bytes = 0;
  if (!dataBytes(iv, 0, bytes))
    fail(path, name + " nests structs or cells deeper than " + std::to_string(kMaxDepth));
  if (bytes > kMaxStructBytes) {
    fail(path,
         name + " announces more than " + std::to_string(kMaxStructBytes >> 20) + " MiB of data");
  }
  // Uncompressed v5 data is stored in the file: at least one byte per element (an element is
  // at most 16 bytes in memory), so more than 16 bytes per file byte is a damaged header.
  if (version == MAT_FT_MAT5 && iv->compression == MAT_COMPRESSION_NONE &&
      bytes > mulSat(file_size, 16)) {
    fail(path, name + " announces " + std::to_string(bytes) + " bytes of data, the file has " +
                   std::to_string(file_size));
  }

  MatVar var(Mat_VarRead(file.mat, name.c_str()));
  if (var.var == nullptr) fail(path, "cannot read " + name + matioSays());
  matvar_t* s = var.var;
  if (s->class_type != MAT_C_STRUCT || numel(s) != 1 || s->data == nullptr)
    fail(path, name + " changed between its header and its data" + matioSays());
  const int kf = findField(s, "faces");
  const int kv = findField(s, "vertices");
  if (kf < 0 || kv < 0) fail(path, name + " lost its fields on reading" + matioSays());
  char* const* fnames = Mat_VarGetStructFieldnames(s);
  const std::string fname = name + "." + fnames[kf];
  const std::string vname = name + "." + fnames[kv];
  const matvar_t* faces = Mat_VarGetStructFieldByIndex(s, static_cast<std::size_t>(kf), 0);
  const matvar_t* verts = Mat_VarGetStructFieldByIndex(s, static_cast<std::size_t>(kv), 0);
  const std::size_t nf = checkField(path, fname, faces, "triangle");
  const std::size_t nv = checkField(path, vname, verts, "vertex");

  FaceVertex out;
  out.vertices.resize(nv);
  for (std::size_t i = 0; i < nv; ++i) {  // column-major: (i, k) at i + k * rows
    for (int k = 0; k < 3; ++k) {
      const double x = element(verts, i + static_cast<std::size_t>(k) * nv);
      if (!std::isfinite(x)) {
        fail(path,
             vname + " row " + std::to_string(i + 1) + " has a non-finite (NaN or inf) coordinate");
      }
      out.vertices[i][k] = x;
    }
  }
  out.triangles.resize(nf);
  for (std::size_t i = 0; i < nf; ++i) {
    for (int k = 0; k < 3; ++k) {
      const double x = element(faces, i + static_cast<std::size_t>(k) * nf);
      if (!(x == std::floor(x))) {
        fail(path, fname + " row " + std::to_string(i + 1) + " holds " + number(x) +
                       ", not an integer vertex index");
      }
      if (x < 1 || x > static_cast<double>(nv)) {
        fail(path, fname + " row " + std::to_string(i + 1) + " uses vertex " + number(x) +
                       ", outside 1.." + std::to_string(nv) + " (faces are 1-based)");
      }
      out.triangles[i][k] = static_cast<int>(x) - 1;
    }
  }
  return out;
}

}  // namespace ctr::anatomy::detail
