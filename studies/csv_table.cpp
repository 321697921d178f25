#include "studies/csv_table.h"

#include <cmath>
#include <cstdio>

#include "engine/core/atomic_file.h"

namespace catra {

CsvTable::CsvTable(const std::vector<std::string>& header) : columns_(header.size()) { add(header); }

std::string CsvTable::num(double x) {
  if (!std::isfinite(x)) return "";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.8g", x);
  return buf;
}

std::string CsvTable::num(const nlohmann::ordered_json& j) { return j.is_number() ? num(j.get<double>()) : ""; }

void CsvTable::add(const std::vector<std::string>& cells) {
  CATRA_CHECK(cells.size() == columns_, "a CSV row has as many cells as the header");
  for (std::size_t k = 0; k < cells.size(); ++k) {
    if (k) out_ << ',';
    const std::string& c = cells[k];
    if (c.find_first_of(",\"\r\n") != std::string::npos) {
      out_ << '"';
      for (char ch : c) out_ << (ch == '"' ? "\"\"" : std::string(1, ch));
      out_ << '"';
    } else {
      out_ << c;
    }
  }
  out_ << '\n';
}

Status CsvTable::write(const std::string& path, std::vector<std::string>* written) const {
  CATRA_TRY(write_file_atomically(path, out_.str()));
  if (written) written->push_back(path);
  return {};
}

}  // namespace catra
