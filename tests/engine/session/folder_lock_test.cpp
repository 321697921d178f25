// FolderLock (issue 12): one holder per folder; the second is told who.
#include "engine/session/folder_lock.h"

#include <unistd.h>

#include <filesystem>

#include <gtest/gtest.h>

#include "tests/test_support.h"

namespace catra {
namespace {

TEST(FolderLock, ASecondHolderIsRefusedAndToldWhoHasIt) {
  const std::string dir = test::temp_dir("folder-lock");
  auto first = FolderLock::acquire(dir, "session");
  ASSERT_TRUE(first.ok()) << first.error().message;
  EXPECT_TRUE(first.value().held());
  // flock belongs to an open file description: a second open, even in this
  // process, is a second holder.
  auto second = FolderLock::acquire(dir, "session");
  ASSERT_FALSE(second.ok());
  EXPECT_NE(second.error().message.find(dir + ": the session is in use by process " + std::to_string(::getpid())),
            std::string::npos)
      << second.error().message;
}

TEST(FolderLock, IsFreeAgainOnceItsHolderLetsGo) {
  const std::string dir = test::temp_dir("folder-lock-release");
  {
    auto first = FolderLock::acquire(dir, "study");
    ASSERT_TRUE(first.ok());
    FolderLock moved = std::move(first).value();  // the move keeps it held
    EXPECT_TRUE(moved.held());
    EXPECT_FALSE(FolderLock::acquire(dir, "study").ok());
  }
  EXPECT_TRUE(FolderLock::acquire(dir, "study").ok());
}

TEST(FolderLock, AMissingFolderIsAClearError) {
  auto r = FolderLock::acquire("/nonexistent/catra-lock-dir", "session");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("/nonexistent/catra-lock-dir"), std::string::npos) << r.error().message;
}

}  // namespace
}  // namespace catra
