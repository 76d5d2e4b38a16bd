#!/usr/bin/python3
"""Tests of tools/check_sizes.py: its C++ scanner, and planted oversize files and functions that must fail.

Run: /usr/bin/python3 tests/tools/check_sizes_test.py   (CTest: sizes_selftest)
"""
import pathlib
import sys
import tempfile
import unittest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "tools"))
import check_sizes  # noqa: E402


def function_text(name: str, lines: int) -> str:
    """A function of exactly `lines` lines (signature, body, closing brace)."""
    assert lines >= 2
    return f"void {name}(int x) {{\n" + "  x += 1;\n" * (lines - 2) + "}\n"


def scan(text: str) -> dict:
    return {f.name: f.lines for f in check_sizes.functions_of(text)}


class ScannerTest(unittest.TestCase):
    def test_literals_comments_and_directives_hide_their_braces(self):
        text = (
            "#define OPEN {\n"
            "#define LONG_MACRO(x) \\\n"
            "  { x }\n"
            "namespace a::b {\n"
            "void F() {\n"
            "  const char* s = \"}{ \\\" }\";\n"
            "  char c = '{', d = '\\'';\n"
            "  auto r = R\"x(}} \" )\" {)x\";\n"
            "  int n = 1'000'000;  // }\n"
            "  /* } */ int m = 0x1'FF;\n"
            "}\n"
            "}  // namespace a::b\n")
        self.assertEqual(scan(text), {"F": 7})

    def test_lambdas_and_blocks_belong_to_their_function(self):
        text = ("int G() {\n"
                "  auto f = [](int v) {\n"
                "    return v + 1;\n"
                "  };\n"
                "  { int inner = f(1); }\n"
                "  return f(2);\n"
                "}\n")
        self.assertEqual(scan(text), {"G": 7})

    def test_classes_constructors_and_operators(self):
        text = ("namespace n {\n"
                "template <class T>\n"
                "struct Box : Base<decltype(T())> {\n"
                " public:\n"
                "  Box(int a) noexcept : a_{a}, b_(2), c_{Make({1, 2})} {\n"
                "    a_ += 1;\n"
                "  }\n"
                "  bool operator()(int v) const { return v < a_; }\n"
                "  explicit operator bool() const {\n"
                "    return a_ > 0;\n"
                "  }\n"
                "  int a_{0};\n"
                "  std::function<void(int)> f_{};\n"
                "  enum class Kind { kA, kB };\n"
                "};\n"
                "const int kTable[] = {1, 2, 3};\n"
                "Box<int> kBox{3};\n"
                "auto kLambda = [](int v) {\n"
                "  return v;\n"
                "};\n"
                "void Box<int>::Outer::Method(int x) const\n"
                "    noexcept {\n"
                "  x += 1;\n"
                "}\n"
                "}\n")
        self.assertEqual(scan(text), {"Box::Box": 3, "Box::operator()": 1, "Box::operator bool": 3,
                                      "kLambda": 3, "Box::Outer::Method": 4})

    def test_unbalanced_braces_are_an_error(self):
        with self.assertRaises(check_sizes.ScanError):
            scan("void F() {\n  if (x) {\n}\n")
        with self.assertRaises(check_sizes.ScanError):
            scan("void F() {}\n}\n")


class CheckTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.root = pathlib.Path(self.dir.name)

    def tearDown(self):
        self.dir.cleanup()

    def plant(self, rel: str, text: str) -> None:
        path = self.root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)

    def check(self, pending=None, exceptions=None):
        ok, report = check_sizes.check(self.root, pending=pending or {}, exceptions=exceptions or {})
        return ok, "\n".join(report)

    def test_a_small_tree_passes(self):
        self.plant("sim/a.cpp", function_text("F", 80))
        self.plant("tests/sim/a_test.cpp", function_text("LongTest", 300))  # tests/ has no function limit
        ok, report = self.check()
        self.assertTrue(ok, report)
        self.assertIn("check_sizes: 2 files", report)

    def test_a_file_over_800_lines_fails(self):
        self.plant("sim/a.h", "\n" * 800)
        self.assertTrue(self.check()[0])
        self.plant("sim/a.h", "\n" * 801)
        ok, report = self.check()
        self.assertFalse(ok)
        self.assertIn("sim/a.h: 801 lines", report)
        self.plant("tests/big_test.cpp", "\n" * 801)  # the file limit holds in tests/ too
        self.plant("sim/a.h", "\n")
        self.assertFalse(self.check()[0])

    def test_a_function_over_80_lines_fails(self):
        self.plant("render/a.cpp", function_text("Short", 10) + function_text("Long", 81))
        ok, report = self.check()
        self.assertFalse(ok)
        self.assertIn("render/a.cpp:Long: 81 lines (limit 80)", report)
        self.assertIn("   81    80  FAIL", report)  # the offenders table

    def test_picp_steps_have_60_lines(self):
        self.plant("slam/picp.cpp", function_text("Step", 60))
        self.plant("slam/other.cpp", function_text("Step", 80))
        self.assertTrue(self.check()[0])
        self.plant("slam/picp.cpp", function_text("Step", 61))
        ok, report = self.check()
        self.assertFalse(ok)
        self.assertIn("slam/picp.cpp:Step: 61 lines (limit 60)", report)

    def test_pending_cuts_only_shrink(self):
        key = "vehicle/a.cpp:Long"
        self.plant("vehicle/a.cpp", function_text("Long", 90))
        self.assertTrue(self.check(pending={key: 90})[0])
        self.assertTrue(self.check(pending={key: 95})[0])  # shorter than recorded: passes (lower the entry)
        self.plant("vehicle/a.cpp", function_text("Long", 91))
        ok, report = self.check(pending={key: 90})
        self.assertFalse(ok)
        self.assertIn("longer than the 90 recorded", report)
        self.plant("vehicle/a.cpp", function_text("Long", 80))
        ok, report = self.check(pending={key: 90})
        self.assertFalse(ok)
        self.assertIn("delete its PENDING_CUTS entry", report)
        self.plant("vehicle/a.cpp", function_text("Long", 90) + function_text("Other", 85))
        ok, report = self.check(pending={key: 90})
        self.assertFalse(ok)
        self.assertIn("vehicle/a.cpp:Other: 85 lines", report)

    def test_a_stale_or_moved_entry_fails(self):
        self.plant("bench/b.cpp", function_text("Long", 90))
        ok, report = self.check(pending={"tools/a.cpp:Long": 90})
        self.assertFalse(ok)
        self.assertIn("tools/a.cpp:Long: no such long function", report)
        self.assertIn("moved to bench/b.cpp:Long?", report)
        self.assertTrue(self.check(pending={"bench/b.cpp:Long": 90})[0])

    def test_exceptions_are_few(self):
        self.plant("sim/a.cpp", function_text("Table", 120))
        self.assertTrue(self.check(exceptions={"sim/a.cpp:Table": (120, "a table")})[0])
        self.assertFalse(self.check(exceptions={"sim/a.cpp:Table": (119, "a table")})[0])
        six = {f"sim/a.cpp:X{i}": (100, "") for i in range(5)}
        six["sim/a.cpp:Table"] = (120, "a table")
        ok, report = self.check(exceptions=six)
        self.assertFalse(ok)
        self.assertIn("at most 5", report)

    def test_same_named_functions_are_numbered(self):
        self.plant("sim/a.cpp", function_text("F", 10) + function_text("F", 90))
        ok, report = self.check()
        self.assertIn("sim/a.cpp:F#2: 90 lines", report)
        self.assertTrue(self.check(pending={"sim/a.cpp:F#2": 90})[0])

    def test_the_committed_lists_obey_their_rules(self):
        self.assertLessEqual(len(check_sizes.EXCEPTIONS), check_sizes.MAX_EXCEPTIONS)
        for key, lines in check_sizes.PENDING_CUTS.items():
            self.assertGreater(lines, check_sizes.function_limit(key.split(":", 1)[0]), key)


if __name__ == "__main__":
    unittest.main()
