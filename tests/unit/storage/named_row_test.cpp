#include "server/storage/named_row.hpp"

#include <gtest/gtest.h>

#include "shared/core/error.hpp"

namespace leadtime::storage {
namespace {

TEST(NamedRow, ReadsEachColumnByItsNameWhereverTheSelectPutsIt) {
  Database db(":memory:");
  db.exec(
      "CREATE TABLE t (id INTEGER, score REAL, label TEXT, missing TEXT);"
      "INSERT INTO t VALUES (7, 2.5, 'seven', NULL)");
  for (const char* sql : {"SELECT id, score, label, missing FROM t", "SELECT missing, label, score, id FROM t"}) {
    Statement q(db, sql);
    ASSERT_TRUE(q.step());
    const NamedRow r(q);
    EXPECT_EQ(r.integer("id"), 7) << sql;
    EXPECT_DOUBLE_EQ(r.real("score"), 2.5) << sql;
    EXPECT_EQ(r.text("label"), "seven") << sql;
    EXPECT_TRUE(r.is_null("missing")) << sql;
    EXPECT_FALSE(r.optional_text("missing").has_value()) << sql;
    EXPECT_EQ(r.optional_integer("id"), 7) << sql;
    EXPECT_EQ(r.optional_real("score"), 2.5) << sql;
  }
  Statement aliased(db, "SELECT t.id * 2 AS twice, (SELECT COUNT(*) FROM t) AS n FROM t");
  ASSERT_TRUE(aliased.step());
  EXPECT_EQ(NamedRow(aliased).integer("twice"), 14);
  EXPECT_EQ(NamedRow(aliased).integer("n"), 1);
}

TEST(NamedRow, ANameTheResultDoesNotHaveIsNamedWithTheColumnsItHas) {
  Database db(":memory:");
  Statement q(db, "SELECT 1 AS one, 'x' AS two");
  ASSERT_TRUE(q.step());
  try {
    (void)NamedRow(q).integer("three");
    FAIL() << "read a column that is not there";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "no column 'three' in this result (its columns: one, two)");
  }
}

TEST(NamedRow, AnUnsetOptionalIsBoundAsNull) {
  Database db(":memory:");
  db.exec("CREATE TABLE v (i INTEGER, r REAL, s TEXT)");
  Statement ins(db, "INSERT INTO v VALUES (?, ?, ?)");
  bind_or_null(ins, 1, std::optional<int>(4));
  bind_or_null(ins, 2, std::optional<double>());
  bind_or_null(ins, 3, std::optional<std::string>("four"));
  ins.run();
  bind_or_null(ins, 1, std::optional<long long>());
  bind_or_null(ins, 2, std::optional<double>(0.25));
  bind_or_null(ins, 3, std::optional<std::string>());
  ins.run();
  Statement q(db, "SELECT COUNT(i) AS ints, COUNT(r) AS reals, COUNT(s) AS texts, SUM(i) AS i, SUM(r) AS r FROM v");
  ASSERT_TRUE(q.step());
  const NamedRow row(q);
  EXPECT_EQ(row.integer("ints"), 1);
  EXPECT_EQ(row.integer("reals"), 1);
  EXPECT_EQ(row.integer("texts"), 1);
  EXPECT_EQ(row.integer("i"), 4);
  EXPECT_DOUBLE_EQ(row.real("r"), 0.25);
}

}  // namespace
}  // namespace leadtime::storage
