#include <gtest/gtest.h>
#include "slam/usbl_aided.h"
TEST(UsblAided, Placeholder) {}
