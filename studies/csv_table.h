// A CSV table (RFC 4180): a header, then rows of cells; a cell holding a
// comma, a quote or a line break is quoted, its quotes doubled. Numbers are
// written with up to 8 significant digits, so the same results give the
// same bytes on every machine; a value that is not finite (or absent) is an
// empty cell, which R's read.csv and pandas read as NA.
#pragma once

#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/base/error.h"

namespace catra {

class CsvTable {
 public:
  explicit CsvTable(const std::vector<std::string>& header);
  static std::string num(double x);
  // A JSON number as num(); anything else (null, absent) as an empty cell.
  static std::string num(const nlohmann::ordered_json& j);
  // Appends a row; it has as many cells as the header.
  void add(const std::vector<std::string>& cells);
  std::string text() const { return out_.str(); }
  // Writes the table atomically; appends `path` to `written` when given.
  Status write(const std::string& path, std::vector<std::string>* written) const;

 private:
  std::size_t columns_;
  std::ostringstream out_;
};

}  // namespace catra
