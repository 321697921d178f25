// docs/eye-file.md is the eye file's reference (issue 13): every example on
// the page is an eye file catra reads, and every key the parser reads, on
// those examples, the example eyes and the built-in default eye, is named on
// the page by its full path (`opacity[].radii_mm`).
#include <filesystem>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include "engine/core/config_table.h"
#include "observers/eye.h"
#include "tests/test_support.h"

namespace catra {
namespace {

namespace fs = std::filesystem;

// A 4 x 4 grey PNG, for the example whose region is traced from an image.
void write_png(const std::string& path) {
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out) << OIIO::geterror();
  const OIIO::ImageSpec spec(4, 4, 1, OIIO::TypeDesc::UINT8);
  const std::vector<unsigned char> codes(16, 128);
  ASSERT_TRUE(out->open(path, spec)) << out->geterror();
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, codes.data())) << out->geterror();
  ASSERT_TRUE(out->close());
}

TEST(EyeFileDocs, EveryExampleIsAnEyeFileCatraReads) {
  const std::string page = test::docs_page("eye-file.md");
  const auto examples = test::doc_examples(page, "eye");
  ASSERT_GE(examples.size(), 3u) << "docs/eye-file.md lost its examples";
  for (std::size_t i = 0; i < examples.size(); ++i) {
    const auto eye = parse_eye_toml(examples[i], "docs/eye-file.md example " + std::to_string(i + 1), ".");
    EXPECT_TRUE(eye.ok()) << eye.error().message;
  }
  // The image example reads the image beside it.
  const auto with_files = test::doc_examples(page, "eye-needs-files");
  ASSERT_EQ(with_files.size(), 1u);
  const std::string dir = test::temp_dir("eye-docs-image");
  write_png(dir + "/cataract-map.png");
  const auto eye = parse_eye_toml(with_files[0], "docs/eye-file.md image example", dir);
  EXPECT_TRUE(eye.ok()) << eye.error().message;
}

TEST(EyeFileDocs, EveryKeyTheParserReadsIsOnThePage) {
  const std::string page = test::docs_page("eye-file.md");
  const std::string dir = test::temp_dir("eye-docs-keys");
  write_png(dir + "/cataract-map.png");
  KeyRecorder recorder;
  for (const auto& text : test::doc_examples(page, "eye")) (void)parse_eye_toml(text, "example", ".");
  for (const auto& text : test::doc_examples(page, "eye-needs-files")) (void)parse_eye_toml(text, "example", dir);
  (void)parse_eye_toml(default_eye_toml(), "built-in default eye", ".");
  for (const auto& entry : fs::directory_iterator(std::string(CATRA_TEST_DATA) + "/eyes")) {
    (void)load_eye_file(entry.path().string());
  }
  // Every shape and the observer table were read: the recorder saw them.
  for (const char* key : {"opacity[].points_mm", "opacity[].file", "opacity[].inner_radius_mm",
                          "observer.lapse_rate", "optics.pupil_radius_mm"}) {
    EXPECT_EQ(recorder.keys().count(key), 1u) << key << " was never read";
  }
  for (const std::string& key : recorder.keys()) {
    EXPECT_TRUE(test::doc_names(page, key)) << "docs/eye-file.md does not name `" << key << "`";
  }
}

}  // namespace
}  // namespace catra
