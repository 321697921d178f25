// docs/prototype-file.md is the prototype file's reference (issue 13): every
// example on the page is a prototype file catra reads, and every key the
// parser reads, on those examples and on the built-in prototypes written out
// as files, is named on the page.
#include <string>

#include <gtest/gtest.h>

#include "engine/core/config_table.h"
#include "engine/optics/prototype.h"
#include "tests/test_support.h"

namespace catra {
namespace {

TEST(PrototypeFileDocs, EveryExampleIsAPrototypeFileCatraReads) {
  const std::string page = test::docs_page("prototype-file.md");
  const auto examples = test::doc_examples(page, "prototype");
  ASSERT_GE(examples.size(), 3u) << "docs/prototype-file.md lost its examples";
  for (std::size_t i = 0; i < examples.size(); ++i) {
    const auto p = parse_prototype_toml(examples[i], "docs/prototype-file.md example " + std::to_string(i + 1));
    EXPECT_TRUE(p.ok()) << p.error().message;
  }
}

TEST(PrototypeFileDocs, EveryKeyTheParserReadsIsOnThePage) {
  const std::string page = test::docs_page("prototype-file.md");
  KeyRecorder recorder;
  for (const auto& text : test::doc_examples(page, "prototype")) (void)parse_prototype_toml(text, "example");
  for (const std::string& name : builtin_prototype_names()) {
    const auto p = parse_prototype_toml(prototype_to_toml(*builtin_prototype(name)), name);
    EXPECT_TRUE(p.ok()) << p.error().message;
  }
  for (const char* key : {"pixel_pitch_mm", "transfer_curve", "pinhole_radius_mm", "near_layer_px", "tests"}) {
    EXPECT_EQ(recorder.keys().count(key), 1u) << key << " was never read";
  }
  for (const std::string& key : recorder.keys()) {
    EXPECT_TRUE(test::doc_names(page, key)) << "docs/prototype-file.md does not name `" << key << "`";
  }
}

}  // namespace
}  // namespace catra
