#include "core/verify/verifier.hpp"

#include <gtest/gtest.h>

TEST(Verifier, LoadsCascades) { EXPECT_NO_THROW(att::core::verify::Verifier v); }
