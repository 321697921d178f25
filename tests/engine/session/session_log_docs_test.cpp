// docs/session-log.md is the session log's reference (issue 13): its tables,
// their columns in order and each column's type are those of a log catra
// creates today (SQLite's own account of the file: sqlite_master and
// PRAGMA table_info).
#include <sqlite3.h>

#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "engine/session/session_log.h"
#include "tests/test_support.h"

namespace catra {
namespace {

using Columns = std::vector<std::pair<std::string, std::string>>;  // name, type

// Rows of a query's first two text columns.
std::vector<std::pair<std::string, std::string>> rows(sqlite3* db, const std::string& sql, int first, int second) {
  std::vector<std::pair<std::string, std::string>> out;
  sqlite3_stmt* st = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  while (st && sqlite3_step(st) == SQLITE_ROW) {
    auto text = [&](int c) {
      const unsigned char* t = sqlite3_column_text(st, c);
      return t ? std::string(reinterpret_cast<const char*>(t)) : std::string();
    };
    out.emplace_back(text(first), second < 0 ? std::string() : text(second));
  }
  sqlite3_finalize(st);
  return out;
}

std::map<std::string, Columns> schema_of(const std::string& path) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  std::map<std::string, Columns> tables;
  for (const auto& [name, unused] : rows(db, "SELECT name FROM sqlite_master WHERE type = 'table'", 0, -1)) {
    // PRAGMA table_info: cid, name, type, notnull, dflt_value, pk.
    tables[name] = rows(db, "PRAGMA table_info(" + name + ")", 1, 2);
  }
  sqlite3_close(db);
  return tables;
}

// "### Table `NAME`" and the Markdown table under it: first cell the column
// in backticks, second its type.
std::map<std::string, Columns> schema_on_page(const std::string& page) {
  std::map<std::string, Columns> tables;
  std::istringstream in(page);
  std::string line;
  Columns* current = nullptr;
  const std::string heading = "### Table `";
  while (std::getline(in, line)) {
    if (line.rfind(heading, 0) == 0) {
      const std::string name = line.substr(heading.size(), line.find('`', heading.size()) - heading.size());
      current = &tables[name];
      continue;
    }
    if (!current || line.rfind("| `", 0) != 0) continue;
    const std::size_t name_end = line.find('`', 3);
    const std::size_t type_start = line.find('|', name_end) + 1;
    const std::size_t type_end = line.find('|', type_start);
    std::string type = line.substr(type_start, type_end - type_start);
    type.erase(0, type.find_first_not_of(' '));
    type.erase(type.find_last_not_of(' ') + 1);
    current->emplace_back(line.substr(3, name_end - 3), type);
  }
  return tables;
}

TEST(SessionLogDocs, ThePageHasTheTablesAndColumnsOfARealLog) {
  const std::string dir = test::temp_dir("session-log-docs");
  SessionRecord record;
  record.options_json = "{}";
  record.prototype_name = "phone";
  record.observer = "simulated";
  auto log = SessionLog::create(dir + "/session.sqlite", record);
  ASSERT_TRUE(log.ok()) << log.error().message;
  log.value().reset();

  const auto real = schema_of(dir + "/session.sqlite");
  const auto documented = schema_on_page(test::docs_page("session-log.md"));
  ASSERT_EQ(real.size(), 3u);
  EXPECT_EQ(documented, real);
}

}  // namespace
}  // namespace catra
