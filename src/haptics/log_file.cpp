#include "ctr/haptics/log_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "ctr/core/write_all.h"
#include "ctr/haptics/crc32c.h"
#include "log_v1.h"

namespace ctr::haptics {
namespace {

constexpr char kMagic[8] = {'C', 'T', 'R', 'H', 'L', 'O', 'G', '1'};
constexpr std::uint32_t kBlockMagic = 0x314B4C42;  // "BLK1"
constexpr std::size_t kBlockHeader = 20;

template <class T>
void putLe(std::uint8_t*& p, T v) {
  std::uint8_t tmp[sizeof(T)];
  std::memcpy(tmp, &v, sizeof(T));  // this code base targets little-endian hosts (x86, ARM)
  std::memcpy(p, tmp, sizeof(T));
  p += sizeof(T);
}
template <class T>
void getLe(const std::uint8_t*& p, T& v) {
  std::memcpy(&v, p, sizeof(T));
  p += sizeof(T);
}

}  // namespace

LogWriter::LogWriter(const std::string& path, const std::string& header_text,
                     std::uint32_t records_per_block, double start_unix_s)
    : path_(path), what_("session log " + path), per_block_(records_per_block) {
  // No record buffer for a writer whose blocks come whole through writeBlock().
  if (per_block_ > 0) buf_.resize(kBlockHeader + per_block_ * logRecordBytes() + 4);
  writeHeader(header_text, start_unix_s);
}

void LogWriter::writeHeader(const std::string& header_text, double start_unix_s) {
  const std::string& path = path_;
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    throw std::runtime_error("session log " + path + ": cannot create: " + std::strerror(errno));
  }
  std::vector<std::uint8_t> h(8 + 4 + 4 + 8 + 4 + header_text.size() + 4);
  std::uint8_t* p = h.data();
  std::memcpy(p, kMagic, 8);
  p += 8;
  putLe(p, kLogVersion);
  putLe(p, static_cast<std::uint32_t>(logRecordBytes()));
  double start = start_unix_s;
  if (start < 0) {
    timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    start = ts.tv_sec + ts.tv_nsec * 1e-9;
  }
  putLe(p, start);
  putLe(p, static_cast<std::uint32_t>(header_text.size()));
  std::memcpy(p, header_text.data(), header_text.size());
  p += header_text.size();
  putLe(p, crc32c(h.data(), static_cast<std::size_t>(p - h.data())));
  try {
    core::writeAll(fd_, h.data(), h.size(), what_);
  } catch (...) {
    ::close(fd_);
    fd_ = -1;
    ::unlink(path.c_str());  // nothing of this session is in it yet: leave no half header
    throw;
  }
  good_end_ = h.size();
}

LogWriter::~LogWriter() {
  try {
    close();
  } catch (...) {
  }
}

void LogWriter::append(const LogRecord& r) {
  if (per_block_ == 0) throw std::logic_error("LogWriter::append: a blocks-only writer");
  if (fd_ < 0) throw std::runtime_error("session log " + path_ + ": " + failure_);
  encodeLogRecord(r, buf_.data() + kBlockHeader + in_buf_ * logRecordBytes());
  ++records_;
  if (++in_buf_ == per_block_) flush();
}

void LogWriter::flush() {
  if (in_buf_ == 0 || fd_ < 0) return;
  writeBuffered(kLogBlockRecords, in_buf_, in_buf_ * logRecordBytes());
  in_buf_ = 0;
}

void LogWriter::writeSummary(const std::string& text) {
  flush();
  if (fd_ < 0) return;
  std::vector<std::uint8_t> b(kBlockHeader + text.size() + 4);
  std::memcpy(b.data() + kBlockHeader, text.data(), text.size());
  std::swap(b, buf_);
  writeBuffered(kLogBlockSummary, 1, text.size());
  std::swap(b, buf_);
}

void LogWriter::writeBlock(std::uint16_t type, std::uint32_t count, const std::uint8_t* payload,
                           std::size_t n) {
  flush();
  if (fd_ < 0) throw std::runtime_error("session log " + path_ + ": " + failure_);
  std::vector<std::uint8_t> b(kBlockHeader + n + 4);
  if (n > 0) std::memcpy(b.data() + kBlockHeader, payload, n);
  std::swap(b, buf_);
  try {
    writeBuffered(type, count, n);
  } catch (...) {
    std::swap(b, buf_);
    throw;
  }
  std::swap(b, buf_);
}

// The payload is already in buf_ after the header.
void LogWriter::writeBuffered(std::uint16_t type, std::uint32_t count, std::size_t n) {
  std::uint8_t* p = buf_.data();
  putLe(p, kBlockMagic);
  putLe(p, type);
  putLe(p, std::uint16_t{0});
  putLe(p, index_++);
  putLe(p, count);
  putLe(p, static_cast<std::uint32_t>(n));
  std::uint8_t* c = buf_.data() + kBlockHeader + n;
  putLe(c, crc32c(buf_.data(), kBlockHeader + n));
  try {
    core::writeAll(fd_, buf_.data(), kBlockHeader + n + 4, what_);
  } catch (const std::exception& e) {
    // Disk full, file-size limit, I/O error: cut the torn block so that the file ends at its
    // last complete block (a reader then sees a clean end), close it and refuse further writes.
    failure_ = e.what();
    if (::ftruncate(fd_, static_cast<off_t>(good_end_)) != 0) {
      failure_ += " (and the torn block could not be cut)";
    }
    ::fsync(fd_);
    ::close(fd_);
    fd_ = -1;
    in_buf_ = 0;
    throw;
  }
  good_end_ += kBlockHeader + n + 4;
}

void LogWriter::close() {
  if (fd_ < 0) return;
  flush();
  ::fsync(fd_);
  ::close(fd_);
  fd_ = -1;
}

LogReader::LogReader(const std::string& path) : path_(path) { open(); }

void LogReader::open() {
  const std::string& path = path_;
  f_ = std::fopen(path.c_str(), "rb");
  if (!f_)
    throw std::runtime_error("session log " + path + ": cannot open: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(::fileno(f_), &st) != 0 || !S_ISREG(st.st_mode)) {
    std::fclose(f_);
    f_ = nullptr;
    throw std::runtime_error("session log " + path + ": not a regular file");
  }
  file_size_ = static_cast<std::uint64_t>(st.st_size);
  // A constructor that throws runs no destructor: close the file on every refusal below (the
  // fuzzer found the leak: one descriptor per refused file, until fopen failed).
  try {
    readHeader();
  } catch (...) {
    std::fclose(f_);
    f_ = nullptr;
    throw;
  }
}

void LogReader::readHeader() {
  const std::string& path = path_;
  std::uint8_t fixed[28];
  if (std::fread(fixed, 1, sizeof(fixed), f_) != sizeof(fixed) || std::memcmp(fixed, kMagic, 8)) {
    throw std::runtime_error("session log " + path + ": not a CTRGuide haptic session log");
  }
  const std::uint8_t* p = fixed + 8;
  getLe(p, info_.version);
  getLe(p, info_.record_bytes);
  getLe(p, info_.start_unix_s);
  std::uint32_t text_len = 0;
  getLe(p, text_len);
  if (info_.version < 1 || info_.version > kLogVersion) {
    throw std::runtime_error("session log " + path + ": version " + std::to_string(info_.version) +
                             ", this program reads versions 1 to " + std::to_string(kLogVersion));
  }
  const std::size_t want = info_.version == 1 ? v1::recordBytes() : logRecordBytes();
  if (info_.record_bytes != want) {
    throw std::runtime_error("session log " + path + ": bad header (record size " +
                             std::to_string(info_.record_bytes) + ", version " +
                             std::to_string(info_.version) + " has " + std::to_string(want) + ")");
  }
  // Sizes from the file are checked against what the file holds before any read or allocation.
  if (text_len > (1u << 20) || sizeof(fixed) + std::uint64_t{text_len} + 4 > file_size_) {
    throw std::runtime_error("session log " + path + ": truncated header (text of " +
                             std::to_string(text_len) + " bytes, file of " +
                             std::to_string(file_size_) + ")");
  }
  std::vector<std::uint8_t> all(sizeof(fixed) + text_len + 4);
  std::memcpy(all.data(), fixed, sizeof(fixed));
  if (std::fread(all.data() + sizeof(fixed), 1, text_len + 4, f_) != text_len + 4) {
    throw std::runtime_error("session log " + path + ": truncated header");
  }
  const std::uint8_t* c = all.data() + sizeof(fixed) + text_len;
  std::uint32_t crc;
  getLe(c, crc);
  if (crc != crc32c(all.data(), sizeof(fixed) + text_len)) {
    throw std::runtime_error("session log " + path + ": header CRC mismatch");
  }
  info_.header_text.assign(reinterpret_cast<const char*>(all.data() + sizeof(fixed)), text_len);
  pos_ = sizeof(fixed) + std::uint64_t{text_len} + 4;
}

LogReader::~LogReader() {
  if (f_) std::fclose(f_);
}

// One block into block_ (header, payload, CRC checked); false at the end or a bad block.
bool LogReader::readBlock(std::uint16_t& type, std::uint32_t& count, std::uint32_t& bytes) {
  std::uint8_t h[kBlockHeader];
  const std::size_t got = std::fread(h, 1, sizeof(h), f_);
  if (got == 0) return false;
  if (got != sizeof(h)) {
    info_.clean_end = false;
    info_.end_detail = "truncated block header after block " + std::to_string(info_.blocks);
    return false;
  }
  pos_ += sizeof(h);
  const std::uint8_t* p = h;
  std::uint32_t magic, index;
  std::uint16_t reserved;
  getLe(p, magic);
  getLe(p, type);
  getLe(p, reserved);
  getLe(p, index);
  getLe(p, count);
  getLe(p, bytes);
  if (magic != kBlockMagic || bytes > (64u << 20)) {
    info_.clean_end = false;
    info_.end_detail = "bad block header after block " + std::to_string(info_.blocks);
    return false;
  }
  // The payload must fit in what is left of the file (no allocation the file cannot back).
  if (std::uint64_t{bytes} + 4 > file_size_ - std::min(pos_, file_size_)) {
    info_.clean_end = false;
    info_.end_detail = "truncated block " + std::to_string(index) + " (lost at most that block)";
    return false;
  }
  block_.resize(kBlockHeader + bytes + 4);
  std::memcpy(block_.data(), h, kBlockHeader);
  if (std::fread(block_.data() + kBlockHeader, 1, bytes + 4, f_) != bytes + 4) {
    info_.clean_end = false;
    info_.end_detail = "truncated block " + std::to_string(index) + " (lost at most that block)";
    return false;
  }
  pos_ += std::uint64_t{bytes} + 4;
  const std::uint8_t* c = block_.data() + kBlockHeader + bytes;
  std::uint32_t crc;
  getLe(c, crc);
  if (crc != crc32c(block_.data(), kBlockHeader + bytes)) {
    info_.clean_end = false;
    info_.end_detail = "CRC mismatch in block " + std::to_string(index);
    return false;
  }
  ++info_.blocks;
  // 64-bit product: a 32-bit count * record_bytes can wrap around to `bytes` (a crafted log
  // would then have a reader read far past the block). A records block whose size is not its
  // count of records is damage, not an end: reading stops there, the records before it kept.
  if (type == kLogBlockRecords &&
      std::uint64_t{bytes} != std::uint64_t{count} * info_.record_bytes) {
    info_.clean_end = false;
    info_.end_detail = "damaged block " + std::to_string(info_.blocks - 1) + ": claims " +
                       std::to_string(count) + " records of " + std::to_string(info_.record_bytes) +
                       " bytes in " + std::to_string(bytes) + " bytes (records before it kept)";
    return false;
  }
  if (type == kLogBlockSummary) {
    info_.summary.assign(reinterpret_cast<const char*>(block_.data() + kBlockHeader), bytes);
  }
  return true;
}

bool LogReader::nextBlock(std::uint16_t& type, std::uint32_t& count, const std::uint8_t*& payload,
                          std::uint32_t& bytes) {
  if (!readBlock(type, count, bytes)) return false;
  payload = block_.data() + kBlockHeader;
  return true;
}

void LogReader::record(const std::uint8_t* payload, std::uint32_t i, LogRecord& r) const {
  const std::uint8_t* p = payload + std::size_t{i} * info_.record_bytes;
  if (info_.version == 1) {
    v1::decodeRecord(p, r);
  } else {
    decodeLogRecord(p, r);
  }
}

bool LogReader::loadBlock() {
  for (;;) {
    std::uint16_t type;
    std::uint32_t count, bytes;
    if (!readBlock(type, count, bytes)) return false;
    if (type != kLogBlockRecords) continue;
    block_count_ = count;
    block_pos_ = 0;
    return true;
  }
}

bool LogReader::next(LogRecord& r) {
  while (block_pos_ >= block_count_) {
    if (!loadBlock()) return false;
  }
  record(block_.data() + kBlockHeader, block_pos_, r);
  ++block_pos_;
  if (info_.records == 0) info_.first_t_s = r.t_s;
  info_.last_t_s = r.t_s;
  ++info_.records;
  return true;
}

LogInfo LogReader::readAll() {
  LogRecord r;
  while (next(r)) {
  }
  return info_;
}

std::uint64_t exportCsv(const std::string& log_path, const std::string& csv_path) {
  LogReader reader(log_path);
  std::ofstream out(csv_path);
  if (!out) throw std::runtime_error("cannot write " + csv_path);
  writeLogRecordCsvHeader(out);
  out.precision(9);
  LogRecord r;
  std::uint64_t rows = 0;
  while (reader.next(r)) {
    writeLogRecordCsvRow(out, r);
    ++rows;
  }
  if (!out) throw std::runtime_error("writing " + csv_path + " failed");
  return rows;
}

}  // namespace ctr::haptics
