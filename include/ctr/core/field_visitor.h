#pragma once
// Field-by-field visiting of plain log records, shared by the haptics log (v1) and the session
// log (v2): each format lists its fields once, in file order, and the same list serves size,
// serialisation, comparison and the CSV export. Names are built only when kNames (the CSV
// header); the hot paths get the base name and allocate nothing.

#include <cstddef>
#include <ostream>
#include <string>

namespace ctr::core {

template <bool kNames, class F>
struct FieldVisitor {
  F& f;
  /// A scalar field.
  template <class T>
  void operator()(const char* name, T& v) {
    f(name, v);
  }
  /// A 3-vector as name_x, name_y, name_z.
  template <class V>
  void vec(const char* base, V& v) {
    static const char* kXyz[3] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i) {
      if constexpr (kNames) {
        f((std::string(base) + "_" + kXyz[i]).c_str(), v[i]);
      } else {
        f(base, v[i]);
      }
    }
  }
  /// n elements as name0, name1, ...
  template <class A>
  void arr(const char* base, A& a, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      if constexpr (kNames) {
        f((std::string(base) + std::to_string(i)).c_str(), a[i]);
      } else {
        f(base, a[i]);
      }
    }
  }
};

/// The CSV header line of a record type: visit(record, f) with names.
template <class R, class Visit>
void writeCsvHeader(std::ostream& out, Visit&& visit_named) {
  R h{};
  bool first = true;
  visit_named(h, [&](const char* name, const auto&) {
    out << (first ? "" : ",") << name;
    first = false;
  });
  out << '\n';
}

/// One CSV row of a record (numbers as the stream's precision prints them; chars as numbers).
template <class R, class Visit>
void writeCsvRow(std::ostream& out, const R& r, Visit&& visit) {
  bool first = true;
  visit(r, [&](const char*, const auto& v) {
    out << (first ? "" : ",") << +v;
    first = false;
  });
  out << '\n';
}

}  // namespace ctr::core
