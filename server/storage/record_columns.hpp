#pragma once

// A recorded table's columns each paired with the record member it is
// written from, and the prepared statement that writes a record that way.
// The binders are chosen at compile time, so writing a row is a run of
// direct sqlite3_bind calls, as hand-written code would make.

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

#include "server/storage/database.hpp"
#include "server/storage/stream_catalog.hpp"

namespace leadtime::storage {

template <class R>
struct RecordColumn {
  using Record = R;
  using Binder = void (*)(Statement&, int index, const R&);

  constexpr RecordColumn(std::string_view name_, Binder bind_, SqlType type_, std::string_view unit_, Clock clock_,
                         std::string_view meaning_, std::string_view written_as_ = {})
      : bind(bind_), spec(name_, type_, unit_, clock_, meaning_, written_as_) {}

  Binder bind;
  ColumnSpec spec;
};

namespace binding {

template <class M>
struct member_pointer;
template <class R, class T>
struct member_pointer<T R::*> {
  using record = R;
};
template <auto Member>
using record_of = typename member_pointer<decltype(Member)>::record;

// A member's value as SQLite stores it: integers (flags and counts too) as
// 64-bit integers, times as nanosecond counts, reals, text.
inline void put(Statement& s, int i, std::int64_t v) {
  s.bind(i, v);
}
inline void put(Statement& s, int i, std::uint64_t v) {
  s.bind(i, static_cast<std::int64_t>(v));
}
inline void put(Statement& s, int i, std::uint32_t v) {
  s.bind(i, static_cast<std::int64_t>(v));
}
inline void put(Statement& s, int i, bool v) {
  s.bind(i, static_cast<std::int64_t>(v));
}
inline void put(Statement& s, int i, double v) {
  s.bind(i, v);
}
inline void put(Statement& s, int i, std::chrono::nanoseconds v) {
  s.bind(i, static_cast<std::int64_t>(v.count()));
}
inline void put(Statement& s, int i, std::string_view v) {
  s.bind(i, v);
}

}  // namespace binding

// The member itself.
template <auto Member>
void member(Statement& s, int i, const binding::record_of<Member>& r) {
  binding::put(s, i, r.*Member);
}

// Element I of an array member (a vector's x, y, z in three columns).
template <auto Member, std::size_t I>
void element(Statement& s, int i, const binding::record_of<Member>& r) {
  binding::put(s, i, (r.*Member)[I]);
}

// A drive command's spin flag as the mode column's text.
template <auto Member>
void drive_mode(Statement& s, int i, const binding::record_of<Member>& r) {
  s.bind(i, std::string_view(r.*Member ? "spin" : "arc"));
}

// Text, NULL when empty.
template <auto Member>
void text_or_null(Statement& s, int i, const binding::record_of<Member>& r) {
  if ((r.*Member).empty()) {
    s.bind_null(i);
  } else {
    s.bind(i, std::string_view(r.*Member));
  }
}

// The descriptors of a record's columns, without the binders.
template <class R, std::size_t N>
constexpr std::array<ColumnSpec, N> column_specs(const RecordColumn<R> (&columns)[N]) {
  std::array<ColumnSpec, N> specs{};
  for (std::size_t i = 0; i < N; ++i) specs[i] = columns[i].spec;
  return specs;
}

// One table's prepared statement (insert_sql), reused for every record.
template <const auto& Columns>
class RecordStatement {
 public:
  using Record = typename std::remove_cvref_t<decltype(Columns[0])>::Record;

  // `table`: the descriptor made from Columns (column_specs); throws
  // leadtime::Error when it is not, or when the statement does not prepare.
  RecordStatement(Database& db, const TableSpec& table) : statement_(db, checked_sql(table)) {}

  void write(const Record& r) {
    bind_all(r, std::make_index_sequence<std::size(Columns)>{});
    statement_.run();
  }

 private:
  static std::string checked_sql(const TableSpec& table);

  template <std::size_t... I>
  void bind_all(const Record& r, std::index_sequence<I...> /*columns*/) {
    (Columns[I].bind(statement_, static_cast<int>(I) + 1, r), ...);
  }

  Statement statement_;
};

// Whether `table` lists exactly the names of `columns`, in their order.
template <class R, std::size_t N>
[[nodiscard]] constexpr bool same_columns(const TableSpec& table, const RecordColumn<R> (&columns)[N]) noexcept {
  if (table.columns.size() != N) return false;
  for (std::size_t i = 0; i < N; ++i) {
    if (table.columns[i].name != columns[i].spec.name) return false;
  }
  return true;
}

[[noreturn]] void throw_column_mismatch(const TableSpec& table);

template <const auto& Columns>
std::string RecordStatement<Columns>::checked_sql(const TableSpec& table) {
  if (!same_columns(table, Columns)) throw_column_mismatch(table);
  return insert_sql(table);
}

}  // namespace leadtime::storage
