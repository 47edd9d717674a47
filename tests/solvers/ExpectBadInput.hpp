#pragma once
// Tests assert on an error's kind and key, not on its text (issue 25 §8): the message may be
// reworded, the key a user must fix may not change.
#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "granflow/base/Error.hpp"

namespace granflow::test {

/// f must throw a BadInput naming `key`; returns it (empty if none was thrown) for more checks.
inline BadInput expect_bad_input(const std::function<void()>& f, const std::string& key) {
    try {
        f();
        ADD_FAILURE() << "no error; expected a BadInput naming " << key;
    } catch (const BadInput& e) {
        EXPECT_EQ(e.key(), key) << e.what();
        return e;
    } catch (const Error& e) {
        ADD_FAILURE() << "not a BadInput (kind " << static_cast<int>(e.kind()) << "): " << e.what();
    }
    return BadInput("", "", "");
}

}  // namespace granflow::test
