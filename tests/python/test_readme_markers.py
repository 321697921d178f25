"""scripts/readme_markers.py, the one place the pages' generated sections
are replaced: one section or nothing, on the page it is given, and every
section a script writes is on its page once (and on no other page)."""
import pathlib
import subprocess
import sys
import tempfile
import unittest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))
from readme_markers import markers, replace_section, stamp, update_page  # noqa: E402

# The sections the scripts write (scripts/*.py, update_page calls), and the
# page each is on.
SECTIONS = {
    "paper-scores": "docs/evaluation.md",
    "render-figure5": "docs/evaluation.md",
    "camera-study": "docs/evaluation.md",
    "camera-eval": "docs/evaluation.md",
    "repeatability": "docs/evaluation.md",
    "quest-vs-paper": "docs/evaluation.md",
    "speed-accuracy-charts": "docs/evaluation.md",
    "cli-reference": "docs/cli.md",
}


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

    def test_update_is_all_or_nothing_on_the_page_given(self):
        with tempfile.TemporaryDirectory() as d:
            page = pathlib.Path(d) / "page.md"
            other = pathlib.Path(d) / "other.md"
            original = "<!-- a:begin -->\n1\n<!-- a:end -->\n"
            page.write_text(original)
            other.write_text(original)
            for bad in ({"a": "2", "b": "3"},  # b has no markers
                        {"b": "3", "a": "2"}):
                with self.assertRaises(SystemExit) as cm:
                    update_page(page, bad)
                self.assertIn("<!-- b:begin -->", str(cm.exception.code))
                self.assertIn(str(page), str(cm.exception.code))
                self.assertEqual(page.read_text(), original)
            update_page(page, {"a": "2"})
            self.assertEqual(page.read_text(), "<!-- a:begin -->\n2\n<!-- a:end -->\n")
            self.assertEqual(other.read_text(), original)

    def test_the_command_line_takes_the_page_and_refuses_bad_markers(self):
        script = ROOT / "scripts" / "readme_markers.py"
        with tempfile.TemporaryDirectory() as d:
            page = pathlib.Path(d) / "page.md"
            original = "x\n<!-- a:end -->\n<!-- a:begin -->\n"
            page.write_text(original)
            r = subprocess.run([sys.executable, str(script), str(page), "a"], input="new\n", capture_output=True,
                               text=True)
            self.assertNotEqual(r.returncode, 0)
            self.assertIn("comes before", r.stderr)
            self.assertEqual(page.read_text(), original)
            page.write_text("x\n<!-- a:begin -->\nold\n<!-- a:end -->\n")
            r = subprocess.run([sys.executable, str(script), str(page), "a"], input="new\n", capture_output=True,
                               text=True)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertEqual(page.read_text(), "x\n<!-- a:begin -->\nnew\n<!-- a:end -->\n")

    def test_the_stamp_names_the_commit_and_the_machine(self):
        line = stamp()
        self.assertIn("git describe --always --dirty", line)
        self.assertIn("cores (`nproc`)", line)
        self.assertEqual(len(line.splitlines()), 1)

    def test_every_section_a_script_writes_is_on_its_page_once(self):
        pages = {p: p.read_text() for p in [ROOT / "README.md"] + sorted((ROOT / "docs").glob("*.md"))}
        for name, page in SECTIONS.items():
            begin, end = markers(name)
            for path, text in pages.items():
                expected = (1, 1) if path == ROOT / page else (0, 0)
                self.assertEqual((text.count(begin), text.count(end)), expected, f"{name} on {path}")
            text = pages[ROOT / page]
            self.assertLess(text.index(begin), text.index(end), name)
        scripts = {p.name: p.read_text() for p in (ROOT / "scripts").glob("*.py") if p.name != "readme_markers.py"}
        for name, page in SECTIONS.items():
            writers = [s for s, text in scripts.items() if f'"{name}"' in text]
            self.assertTrue(writers, f"no script writes {name}")
            for s in writers:
                self.assertIn(f'"{page}"', scripts[s], f"{s} writes {name}, which is on {page}")
        # No script writes into the README any more.
        for s, text in scripts.items():
            self.assertNotIn('"README.md"', text, s)


if __name__ == "__main__":
    unittest.main()
