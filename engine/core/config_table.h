// A TOML table read through a record of what was read (architecture.md,
// "Configuration"): every getter notes its key, and `finish()` turns any key
// that nobody asked for into an error, so a misspelt key is never ignored.
//
// Errors name the file, the key (with its path, e.g. `opacity[2].radii_mm`)
// and the rule, and carry the offending value where there is one.
#pragma once

#include <array>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "engine/base/error.h"

namespace catra {

// While one lives, every key any ConfigTable of this thread is asked for is
// noted here by its full path, elements of arrays of tables as `[]`
// (`opacity[].radii_mm`). The tests use it to check that the reference pages
// in docs/ name every key a parser reads.
class KeyRecorder {
 public:
  KeyRecorder();
  ~KeyRecorder();
  KeyRecorder(const KeyRecorder&) = delete;
  KeyRecorder& operator=(const KeyRecorder&) = delete;
  const std::set<std::string>& keys() const { return keys_; }

 private:
  friend class ConfigTable;
  KeyRecorder* outer_;
  std::set<std::string> keys_;
};

class ConfigTable {
 public:
  // `file` and `path` only label messages; `path` is "" for the top level.
  ConfigTable(const toml::table& table, std::string file, std::string path);

  bool has(const std::string& key) const;

  // Each getter returns the value, or the default when absent, or an Error
  // when the key is present with the wrong type. Numbers accept integers.
  Result<std::optional<double>> number(const std::string& key);
  Result<std::optional<std::string>> string(const std::string& key);
  Result<std::optional<int>> integer(const std::string& key);
  Result<std::optional<std::array<double, 2>>> pair(const std::string& key);
  Result<std::optional<std::vector<std::array<double, 2>>>> points(const std::string& key);
  Result<std::optional<std::vector<std::string>>> strings(const std::string& key);
  Result<std::optional<std::vector<double>>> numbers(const std::string& key);
  Result<std::optional<bool>> boolean(const std::string& key);
  // A sub-table, or an array of sub-tables.
  Result<std::optional<ConfigTable>> table(const std::string& key);
  Result<std::vector<ConfigTable>> table_array(const std::string& key);

  // Required forms: absent is an error naming the key.
  Result<double> required_number(const std::string& key);
  Result<std::string> required_string(const std::string& key);

  // An Error for `key` with the given rule; the text is "FILE: key `P`: RULE".
  Error error(const std::string& key, const std::string& rule) const;

  // Fails on the first key that was never read.
  Status finish() const;

  const std::string& file() const { return file_; }
  std::string key_path(const std::string& key) const;

 private:
  void note_read(const std::string& key);
  const toml::table* table_;
  std::string file_;
  std::string path_;
  std::set<std::string> read_;
};

// Parses a TOML file, or an Error naming the file and the parser's complaint.
Result<toml::table> parse_toml_file(const std::string& file);
Result<toml::table> parse_toml_text(const std::string& text, const std::string& label);

// "1.3" with no trailing zeros, for messages.
std::string format_number(double x);

}  // namespace catra
