"""scripts/readme_markers.py, the one place the README's generated sections
are replaced: one section or nothing, and every section a script writes is
in the README once."""
import pathlib
import sys
import tempfile
import unittest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))
from readme_markers import markers, replace_section, update_readme  # noqa: E402

# The sections the scripts write (scripts/*.py, update_readme calls).
SECTIONS = ["paper-scores", "render-figure5", "camera-study", "camera-eval", "repeatability", "quest-vs-paper",
            "cli-reference"]


class ReadmeMarkers(unittest.TestCase):
    def test_replaces_only_the_section(self):
        text = "intro\n<!-- t:begin -->\nold\nlines\n<!-- t:end -->\noutro\n<!-- u:begin -->\nkept\n<!-- u:end -->\n"
        self.assertEqual(replace_section(text, "t", "new"),
                         "intro\n<!-- t:begin -->\nnew\n<!-- t:end -->\noutro\n<!-- u:begin -->\nkept\n<!-- u:end -->\n")

    def test_refuses_missing_doubled_or_reversed_markers(self):
        for bad in ["no markers", "<!-- t:begin -->\nx\n", "x\n<!-- t:end -->",
                    "<!-- t:begin -->a<!-- t:end --><!-- t:begin -->b<!-- t:end -->",
                    "<!-- t:end -->\nx\n<!-- t:begin -->"]:
            with self.assertRaises(ValueError, msg=bad):
                replace_section(bad, "t", "new")

    def test_update_is_all_or_nothing(self):
        with tempfile.TemporaryDirectory() as d:
            path = pathlib.Path(d) / "README.md"
            original = "<!-- a:begin -->\n1\n<!-- a:end -->\n"
            path.write_text(original)
            with self.assertRaises(SystemExit) as cm:
                update_readme(path, {"a": "2", "b": "3"})  # b has no markers
            self.assertIn("<!-- b:begin -->", str(cm.exception.code))
            self.assertEqual(path.read_text(), original)
            update_readme(path, {"a": "2"})
            self.assertEqual(path.read_text(), "<!-- a:begin -->\n2\n<!-- a:end -->\n")

    def test_every_section_a_script_writes_is_in_the_readme_once(self):
        readme = (ROOT / "README.md").read_text()
        for name in SECTIONS:
            begin, end = markers(name)
            self.assertEqual((readme.count(begin), readme.count(end)), (1, 1), name)
            self.assertLess(readme.index(begin), readme.index(end), name)
        scripts = "".join(p.read_text() for p in (ROOT / "scripts").glob("*.py") if p.name != "readme_markers.py")
        for name in SECTIONS:
            self.assertIn(f'"{name}"', scripts, name)


if __name__ == "__main__":
    unittest.main()
