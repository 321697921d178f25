// docs/maps-json.md is the maps.json reference (issue 13): its example is a
// file catra reads, and every field name of that example, and of the same
// maps written back by catra, is named on the page.
#include <set>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/maps/maps_json.h"
#include "tests/test_support.h"

namespace catra {
namespace {

// Every object key, at any depth (arrays of objects included).
template <class Json>
void field_names(const Json& j, std::set<std::string>& out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      out.insert(it.key());
      field_names(it.value(), out);
    }
  } else if (j.is_array()) {
    for (const auto& item : j) field_names(item, out);
  }
}

TEST(MapsJsonDocs, TheExampleIsReadAndEveryFieldIsOnThePage) {
  const std::string page = test::docs_page("maps-json.md");
  const auto examples = test::doc_examples(page, "maps-json");
  ASSERT_EQ(examples.size(), 1u) << "docs/maps-json.md lost its example";
  const auto j = nlohmann::json::parse(examples[0]);
  const auto maps = maps_from_json(j, "docs/maps-json.md example");
  ASSERT_TRUE(maps.ok()) << maps.error().message;

  std::set<std::string> names;
  field_names(j, names);
  field_names(maps_to_json(maps.value()), names);
  for (const char* field : {"schema", "cells", "p_opaque", "attenuation", "responses"}) {
    EXPECT_EQ(names.count(field), 1u) << field << " is not in the example";
  }
  for (const std::string& name : names) {
    EXPECT_TRUE(test::doc_names(page, name)) << "docs/maps-json.md does not name `" << name << "`";
  }
}

}  // namespace
}  // namespace catra
