// placeholder: filled by issue 15
#include <gtest/gtest.h>
