#include "display/calibration/photometer_readings.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <string_view>

namespace catra {

const char* display_layer_name(DisplayLayer layer) { return layer == DisplayLayer::kFar ? "far" : "near"; }

namespace {

std::string trimmed(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string::npos) return "";
  const auto last = s.find_last_not_of(" \t\r");
  return s.substr(first, last - first + 1);
}

// The fields of one line as RFC 4180 has them (what spreadsheets write): a
// field may be quoted, "..." with "" for a quote inside, and a quoted field
// may hold commas. Blanks around a field are dropped; a quote that does not
// close is an error.
Result<std::vector<std::string>> fields(const std::string& line) {
  std::vector<std::string> out;
  std::size_t i = 0;
  for (;;) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    std::string field;
    if (i < line.size() && line[i] == '"') {
      ++i;
      for (;;) {
        if (i >= line.size()) return Error{"a quoted field does not end (a \" without its closing \")"};
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') {
            field += '"';
            i += 2;
            continue;
          }
          ++i;
          break;
        }
        field += line[i++];
      }
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
      if (i < line.size() && line[i] != ',') return Error{"text after a quoted field's closing quote"};
      out.push_back(field);
    } else {
      const std::size_t comma = line.find(',', i);
      out.push_back(trimmed(line.substr(i, comma == std::string::npos ? std::string::npos : comma - i)));
      i = comma == std::string::npos ? line.size() : comma;
    }
    if (i >= line.size()) break;
    ++i;  // the comma
    if (i == line.size()) {
      out.emplace_back();  // a trailing empty field
      break;
    }
  }
  return out;
}

// The whole field as a number of type T, or nothing (from_chars, so that
// neither the locale nor trailing text such as "12abc" gets through).
template <class T>
std::optional<T> parsed(const std::string& field) {
  T value{};
  const char* end = field.data() + field.size();
  auto [ptr, ec] = std::from_chars(field.data(), end, value);
  if (field.empty() || ec != std::errc() || ptr != end) return std::nullopt;
  return value;
}

struct Columns {
  int code = -1;
  int luminance = -1;
  int layer = -1;
  std::size_t count = 0;
};

}  // namespace

Result<std::vector<PhotometerReading>> parse_photometer_csv(const std::string& text, const std::string& label,
                                                            int max_code, DisplayLayer layer) {
  auto at = [&](int line, const std::string& rule) { return Error{label + " line " + std::to_string(line) + ": " + rule}; };
  // A UTF-8 byte-order mark (spreadsheets write one) is not part of the header.
  constexpr std::string_view kBom = "\xEF\xBB\xBF";
  std::istringstream in(text.compare(0, kBom.size(), kBom) == 0 ? text.substr(kBom.size()) : text);
  std::string raw;
  int line = 0;
  std::optional<Columns> columns;
  std::vector<PhotometerReading> readings;
  while (std::getline(in, raw)) {
    ++line;
    const std::string content = trimmed(raw);
    if (content.empty() || content.front() == '#') continue;
    auto split = fields(content);
    if (!split.ok()) return at(line, split.error().message);
    const std::vector<std::string>& cells = split.value();
    if (!columns) {
      if (parsed<double>(cells.front())) {
        return at(line, "missing header line `code,luminance_cd_m2` before the first reading");
      }
      Columns c;
      c.count = cells.size();
      for (std::size_t i = 0; i < cells.size(); ++i) {
        int* slot = cells[i] == "code" ? &c.code : cells[i] == "luminance_cd_m2" ? &c.luminance
                                              : cells[i] == "layer"           ? &c.layer
                                                                              : nullptr;
        if (!slot) {
          return at(line, "the header must name the columns code, luminance_cd_m2 and optionally layer (got `" +
                              cells[i] + "`; the first line that is not a comment is the header)");
        }
        if (*slot >= 0) return at(line, "the header names column `" + cells[i] + "` twice");
        *slot = static_cast<int>(i);
      }
      if (c.code < 0 || c.luminance < 0) {
        return at(line, "the header must name the columns code and luminance_cd_m2 (got `" + content + "`)");
      }
      columns = c;
      continue;
    }
    if (cells.size() != columns->count) {
      return at(line, "expected " + std::to_string(columns->count) + " comma-separated fields as in the header, got " +
                          std::to_string(cells.size()));
    }
    if (columns->layer >= 0) {
      const std::string& name = cells[static_cast<std::size_t>(columns->layer)];
      if (name != "far" && name != "near") return at(line, "column `layer` must be far or near (got `" + name + "`)");
      if (name != display_layer_name(layer)) continue;
    }
    const std::string& code_text = cells[static_cast<std::size_t>(columns->code)];
    const auto code = parsed<long>(code_text);
    if (!code) return at(line, "column `code` must be a whole number (got `" + code_text + "`)");
    if (*code < 0 || *code > max_code) {
      return at(line, "column `code` must be in 0 .. " + std::to_string(max_code) + " (2^bit_depth - 1 of the prototype; got " +
                          code_text + ")");
    }
    const std::string& lum_text = cells[static_cast<std::size_t>(columns->luminance)];
    const auto luminance = parsed<double>(lum_text);
    if (!luminance || !std::isfinite(*luminance)) {
      return at(line, "column `luminance_cd_m2` must be a number (got `" + lum_text + "`)");
    }
    if (*luminance < 0.0) return at(line, "column `luminance_cd_m2` must not be negative (got " + lum_text + ")");
    if (*luminance == 0.0) {
      return at(line, "column `luminance_cd_m2` must be > 0: the fit compares log luminances (a reading below the "
                      "photometer's floor belongs out of the file)");
    }
    readings.push_back({static_cast<int>(*code), *luminance, line});
  }
  if (!columns) return Error{label + ": no header line `code,luminance_cd_m2` (the file has no rows)"};
  std::set<int> codes;
  for (const PhotometerReading& r : readings) codes.insert(r.code);
  if (codes.size() < 3) {
    return Error{label + ": needs readings at 3 or more distinct codes of the " + display_layer_name(layer) +
                 " layer (got " + std::to_string(codes.size()) + "): a transfer curve has 3 parameters"};
  }
  return readings;
}

Result<std::vector<PhotometerReading>> read_photometer_csv(const std::string& file, int max_code, DisplayLayer layer) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return Error{file + ": cannot open the measurements file"};
  std::ostringstream text;
  text << in.rdbuf();
  return parse_photometer_csv(text.str(), file, max_code, layer);
}

}  // namespace catra
