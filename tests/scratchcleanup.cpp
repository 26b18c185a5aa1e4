// Linked into every gtest executable (ls_add_gtest): once all tests of the process have run and
// passed, removes the scratch folders that testutil.h's processScratchDir made for it.
#include <gtest/gtest.h>

#include <filesystem>
#include <system_error>

#include "tests/testutil.h"

namespace {

class ScratchCleanup final : public ::testing::Environment {
public:
    void TearDown() override {
        if (::testing::UnitTest::GetInstance()->Failed())
            return;
        for (const std::string& dir : ls::test::processScratchDirs()) {
            std::error_code ec;
            std::filesystem::remove_all(dir, ec);
        }
    }
};

// gtest owns registered environments.
[[maybe_unused]] ::testing::Environment* const g_cleanup =
    ::testing::AddGlobalTestEnvironment(new ScratchCleanup);

}  // namespace
