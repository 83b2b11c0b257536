// The one translation unit that holds Catch2's main (keeps the other test files quick to build).
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>
