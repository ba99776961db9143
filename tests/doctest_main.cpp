// The one doctest main() shared by every tests/**/*_test.cpp executable,
// compiled once into the static library pdem_doctest_main.
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>
