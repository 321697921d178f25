#include "engine/core/config_table.h"

#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <regex>
#include <sstream>

namespace catra {

ConfigTable::ConfigTable(const toml::table& table, std::string file, std::string path)
    : table_(&table), file_(std::move(file)), path_(std::move(path)) {}

std::string ConfigTable::key_path(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

Error ConfigTable::error(const std::string& key, const std::string& rule) const {
  return Error{file_ + ": key `" + key_path(key) + "`: " + rule};
}

bool ConfigTable::has(const std::string& key) const { return table_->contains(key); }

namespace {
// The recorder of this thread, if one is alive (tests only).
thread_local KeyRecorder* current_recorder = nullptr;
}  // namespace

KeyRecorder::KeyRecorder() : outer_(current_recorder) { current_recorder = this; }
KeyRecorder::~KeyRecorder() { current_recorder = outer_; }

void ConfigTable::note_read(const std::string& key) {
  read_.insert(key);
  if (!current_recorder) return;
  // "opacity[2].radii_mm" -> "opacity[].radii_mm": one name for every element.
  static const std::regex element_index(R"(\[[0-9]+\])");
  const std::string name = std::regex_replace(key_path(key), element_index, "[]");
  for (KeyRecorder* r = current_recorder; r; r = r->outer_) r->keys_.insert(name);
}

namespace {
std::optional<double> as_number(const toml::node& node) {
  if (auto v = node.value<double>(); v && (node.is_floating_point() || node.is_integer())) return *v;
  return std::nullopt;
}
}  // namespace

Result<std::optional<double>> ConfigTable::number(const std::string& key) {
  note_read(key);
  const toml::node* node = table_->get(key);
  if (!node) return std::optional<double>{};
  auto v = as_number(*node);
  if (!v) return error(key, "must be a number");
  return std::optional<double>{*v};
}

Result<std::optional<int>> ConfigTable::integer(const std::string& key) {
  note_read(key);
  const toml::node* node = table_->get(key);
  if (!node) return std::optional<int>{};
  if (!node->is_integer()) return error(key, "must be an integer");
  const std::int64_t v = *node->value<std::int64_t>();
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
    return error(key, "must be an integer in the range of int (got " + std::to_string(v) + ")");
  }
  return std::optional<int>{static_cast<int>(v)};
}

Result<std::optional<std::string>> ConfigTable::string(const std::string& key) {
  note_read(key);
  const toml::node* node = table_->get(key);
  if (!node) return std::optional<std::string>{};
  if (!node->is_string()) return error(key, "must be a string");
  return std::optional<std::string>{*node->value<std::string>()};
}

Result<std::optional<std::array<double, 2>>> ConfigTable::pair(const std::string& key) {
  note_read(key);
  const toml::node* node = table_->get(key);
  if (!node) return std::optional<std::array<double, 2>>{};
  const toml::array* arr = node->as_array();
  if (!arr || arr->size() != 2) return error(key, "must be an array of two numbers");
  std::array<double, 2> out{};
  for (std::size_t i = 0; i < 2; ++i) {
    auto v = as_number(*arr->get(i));
    if (!v) return error(key, "must be an array of two numbers");
    if (!std::isfinite(*v)) return error(key, "must be finite numbers");
    out[i] = *v;
  }
  return std::optional<std::array<double, 2>>{out};
}

Result<std::optional<std::vector<std::array<double, 2>>>> ConfigTable::points(const std::string& key) {
  note_read(key);
  const toml::node* node = table_->get(key);
  if (!node) return std::optional<std::vector<std::array<double, 2>>>{};
  const toml::array* arr = node->as_array();
  if (!arr) return error(key, "must be an array of [x, y] pairs");
  std::vector<std::array<double, 2>> out;
  for (const toml::node& item : *arr) {
    const toml::array* p = item.as_array();
    if (!p || p->size() != 2) return error(key, "must be an array of [x, y] pairs");
    auto x = as_number(*p->get(0));
    auto y = as_number(*p->get(1));
    if (!x || !y) return error(key, "must be an array of [x, y] pairs");
    if (!std::isfinite(*x) || !std::isfinite(*y)) return error(key, "must be finite numbers");
    out.push_back({*x, *y});
  }
  return std::optional<std::vector<std::array<double, 2>>>{std::move(out)};
}

Result<std::optional<std::vector<std::string>>> ConfigTable::strings(const std::string& key) {
  note_read(key);
  const toml::node* node = table_->get(key);
  if (!node) return std::optional<std::vector<std::string>>{};
  const toml::array* arr = node->as_array();
  if (!arr) return error(key, "must be an array of strings");
  std::vector<std::string> out;
  for (const toml::node& item : *arr) {
    if (!item.is_string()) return error(key, "must be an array of strings");
    out.push_back(*item.value<std::string>());
  }
  return std::optional<std::vector<std::string>>{std::move(out)};
}

Result<std::optional<std::vector<double>>> ConfigTable::numbers(const std::string& key) {
  note_read(key);
  const toml::node* node = table_->get(key);
  if (!node) return std::optional<std::vector<double>>{};
  const toml::array* arr = node->as_array();
  if (!arr) return error(key, "must be an array of numbers");
  std::vector<double> out;
  for (const toml::node& item : *arr) {
    auto v = as_number(item);
    if (!v) return error(key, "must be an array of numbers");
    if (!std::isfinite(*v)) return error(key, "must be finite numbers");
    out.push_back(*v);
  }
  return std::optional<std::vector<double>>{std::move(out)};
}

Result<std::optional<bool>> ConfigTable::boolean(const std::string& key) {
  note_read(key);
  const toml::node* node = table_->get(key);
  if (!node) return std::optional<bool>{};
  if (!node->is_boolean()) return error(key, "must be true or false");
  return std::optional<bool>{*node->value<bool>()};
}

Result<std::optional<ConfigTable>> ConfigTable::table(const std::string& key) {
  note_read(key);
  const toml::node* node = table_->get(key);
  if (!node) return std::optional<ConfigTable>{};
  if (!node->is_table()) return error(key, "must be a table");
  return std::optional<ConfigTable>{ConfigTable(*node->as_table(), file_, key_path(key))};
}

Result<std::vector<ConfigTable>> ConfigTable::table_array(const std::string& key) {
  note_read(key);
  std::vector<ConfigTable> out;
  const toml::node* node = table_->get(key);
  if (!node) return out;
  const toml::array* arr = node->as_array();
  if (!arr || !arr->is_array_of_tables()) return error(key, "must be an array of tables ([[" + key + "]])");
  for (std::size_t i = 0; i < arr->size(); ++i) {
    out.emplace_back(*arr->get(i)->as_table(), file_, key_path(key) + "[" + std::to_string(i) + "]");
  }
  return out;
}

Result<double> ConfigTable::required_number(const std::string& key) {
  auto v = number(key);
  CATRA_TRY(v);
  if (!v.value()) return error(key, "is required");
  return *v.value();
}

Result<std::string> ConfigTable::required_string(const std::string& key) {
  auto v = string(key);
  CATRA_TRY(v);
  if (!v.value()) return error(key, "is required");
  return *v.value();
}

Status ConfigTable::finish() const {
  for (const auto& [key, node] : *table_) {
    const std::string k(key.str());
    if (!read_.count(k)) return error(k, "unknown key");
  }
  return {};
}

Result<toml::table> parse_toml_text(const std::string& text, const std::string& label) {
  // Debian's toml++ is a compiled library built with exceptions, so parse
  // errors arrive as toml::parse_error; it stops here, as an Error.
  try {
    return toml::parse(text, label);
  } catch (const toml::parse_error& err) {
    std::ostringstream msg;
    msg << label << ":" << err.source().begin.line << ":" << err.source().begin.column
        << ": not valid TOML: " << err.description();
    return Error{msg.str()};
  }
}

Result<toml::table> parse_toml_file(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return Error{file + ": cannot be read (missing or not readable)"};
  std::ostringstream text;
  text << in.rdbuf();
  return parse_toml_text(text.str(), file);
}

std::string format_number(double x) {
  std::ostringstream s;
  s.precision(10);
  s << x;
  return s.str();
}

}  // namespace catra
