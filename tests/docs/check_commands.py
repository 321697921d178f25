#!/usr/bin/env python3
"""The example command lines of the README and docs/ name real commands and options.

    python3 tests/docs/check_commands.py REPO_ROOT CATRA_BINARY

What is checked, in README.md and docs/*.md:

- every command line in a fenced code block (```sh, ```bash, ```shell,
  ```console or a bare ``` block; ```text and the rest are output, not
  commands) that runs `catra` (also as build/apps/catra, after `VAR=value`,
  `mpirun -np N`, `time` or `$ `), or a script of scripts/ that hands its
  extra arguments to catra (a line `... catra SUB ... "$@"` in the script, as
  scripts/screen.sh hands them to `catra screen`); `\\` and indented lines
  continue a line, `#` starts a comment, `|`, `&&`, `;` end a command;
- every inline code span of the running text that begins with `catra ` (or
  with such a script, or a wrapper before catra), also across a line break.

Each must name a real subcommand (two-word ones too: `catra study run`), only
options that subcommand's `--help` lists (CATRA_BINARY SUB --help, CLI11's
format, read once per command), a value for an option that takes one (an
inline span may end on a bare option: it names the option), no more
positional arguments than the command takes, a value from the list where
--help gives one ({gamma,monotone}), a number where it wants one (INT,
FLOAT), no single-value option twice (also with what the script passes
already), no two options that --help says exclude each other, and in code
blocks no option without the one it needs. Placeholders are values: DIR,
FILE.json, N, `...`. A synopsis (a line with `[`, `(`) reads `|` as "or" and
its options as optional. Lines like `catra truth: eye.toml: ...` (messages)
and `catra COMMAND --help` (a placeholder command) are not command lines.
Nothing is run but the --help of each command.

Prints one line per problem, `PAGE:LINE: ...`, then `N pages, M command
lines, K problems`; exit 1 on any problem.
"""
import os
import pathlib
import re
import shlex
import subprocess
import sys

SHELL_FENCES = {"", "sh", "bash", "shell", "console", "shell-session", "zsh"}
WRAPPERS = {"mpirun", "mpiexec", "time", "env", "exec", "sudo", "nice", "timeout", "xvfb-run", "command"}
SEPARATORS = {"|", "||", "&&", ";", "&"}
KNOWN_TYPES = {"TEXT", "INT", "UINT", "FLOAT", "BOOLEAN", "NUMBER", "CHAR", "ENUM"}
NUMBER = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")
PLACEHOLDER = re.compile(r"^([A-Z][A-Z0-9_]*|\.\.\.|.*\$.*|<.*>)$")


class Option:
    def __init__(self, names, value_type, multi, choices):
        self.names = names
        self.value_type = value_type  # None for a flag
        self.multi = multi
        self.choices = choices
        self.excludes = set()
        self.needs = set()

    @property
    def name(self):
        return max(self.names, key=len)

    @property
    def numeric(self):
        return self.value_type in ("INT", "UINT", "FLOAT", "NUMBER")


class Command:
    def __init__(self, path):
        self.path = path
        self.options = {}
        self.positionals = []  # (name, multi)
        self.subcommands = []

    @property
    def title(self):
        return " ".join(["catra"] + self.path)


def parse_help(path, text):
    """A Command from CLI11's --help TEXT."""
    command, section, last = Command(path), None, None
    for line in text.splitlines():
        header = re.match(r"^(\w+):\s*$", line)
        if header:
            section = header.group(1)
            continue
        entry = re.match(r"^  (\S.*)$", line)
        if not entry or not section:
            continue
        tokens = entry.group(1).split()
        if section == "Options" and tokens[0].startswith("-"):
            names = [re.sub(r"\{.*$", "", n) for n in tokens[0].split(",")]
            names = [n for n in names if n.startswith("-")]
            rest = entry.group(1)[len(tokens[0]):]
            value_type, multi, choices = None, False, None
            if len(tokens) > 1:
                m = re.match(r"^([A-Z][A-Z0-9_]*)(?=$|[:=])", tokens[1])
                after = rest[rest.index(tokens[1]) + len(tokens[1]):]
                if m and (m.group(1) in KNOWN_TYPES or re.match(r"^($|\s{2}| \.\.\.| REQUIRED)", after)):
                    value_type = m.group(1)
                    multi = len(tokens) > 2 and tokens[2] == "..."
                    c = re.search(r"\{([^}]*)\}", tokens[1])
                    if c:
                        choices = set(c.group(1).split(","))
            last = Option(names, value_type, multi, choices)
            for kind, store in (("Excludes:", last.excludes), ("Needs:", last.needs)):
                if kind in tokens:
                    for t in tokens[tokens.index(kind) + 1:]:
                        if not t.startswith("-"):
                            break
                        store.add(t)
            for n in names:
                command.options[n] = last
        elif section == "Positionals":
            command.positionals.append((tokens[0], len(tokens) > 2 and tokens[2] == "..."))
        elif section == "Subcommands":
            command.subcommands.append(tokens[0])
    return command


def load_cli(catra):
    """Every command of CATRA, by its words after `catra` ("" for catra itself)."""
    commands = {}

    def walk(path):
        out = subprocess.run([catra] + path + ["--help"], capture_output=True, text=True, timeout=60)
        if out.returncode != 0:
            raise SystemExit(f"{' '.join([catra] + path)} --help exited {out.returncode}: {out.stderr.strip()}")
        command = parse_help(path, out.stdout)
        commands[" ".join(path)] = command
        for sub in command.subcommands:
            walk(path + [sub])

    walk([])
    return commands


def forwarding_scripts(root, commands):
    """scripts/*.sh that hand "$@" to a catra command: name -> (command words, literal options before "$@")."""
    scripts = {}
    for script in sorted((root / "scripts").glob("*.sh")):
        for line in script.read_text(encoding="utf-8").splitlines():
            m = re.search(r"(?:^|\s)(?:\S*/)?catra\s+(.*?)\"\$@\"", line)
            if not m or line.lstrip().startswith("#"):
                continue
            words = shlex.split(m.group(1))
            path = []
            while words and " ".join(path + [words[0]]) in commands:
                path.append(words.pop(0))
            if path:
                scripts[script.name] = (path, [w for w in words if "$" not in w])
    return scripts


def tokenize(text):
    try:
        return shlex.split(text, comments=True)
    except ValueError:
        return text.split("#", 1)[0].split()


def is_option(token):
    return token.startswith("-") and len(token) > 1 and not NUMBER.match(token)


class Checker:
    def __init__(self, commands, scripts):
        self.commands = commands
        self.scripts = scripts
        self.count = 0
        self.problems = []

    def report(self, where, message):
        self.problems.append(f"{where}: {message}")

    def check_text(self, where, text, inline):
        """Every command of one logical line (INLINE: a code span of the running text)."""
        synopsis = bool(re.search(r"(^|\s)[\[(]|[\])](\s|$)", text))
        tokens = tokenize(text)
        segment = []
        for token in tokens + [";"]:
            if token in SEPARATORS and not (synopsis and token == "|") or token.endswith(";"):
                if token.endswith(";") and token != ";":
                    segment.append(token[:-1])
                self.check_segment(where, segment, inline, synopsis)
                segment = []
            else:
                segment.append(token)

    def check_segment(self, where, tokens, inline, synopsis):
        i = 0
        while i < len(tokens) and re.match(r"^[A-Za-z_][A-Za-z0-9_]*=", tokens[i]):
            i += 1
        if i < len(tokens) and tokens[i] in WRAPPERS:
            while i < len(tokens) and not self.runs_catra(tokens[i]):
                i += 1
        if i >= len(tokens) or not self.runs_catra(tokens[i]):
            return
        program, args = tokens[i], tokens[i + 1:]
        args = self.drop_redirections(args)
        name = os.path.basename(program)
        if name in self.scripts:
            path, preset = self.scripts[name]
            self.count += 1
            self.check_args(where, path, args, inline, synopsis, preset, program)
            return
        words = []
        while args and not is_option(args[0]):
            word = args[0].strip("[(")
            if word in self.commands[" ".join(words)].subcommands:
                words.append(args.pop(0).strip("[("))
                continue
            if not self.commands[" ".join(words)].subcommands:
                break
            if re.match(r"^[a-z][a-z0-9_-]*$", word):
                self.count += 1
                self.report(where, f"{' '.join(['catra'] + words)}: no such subcommand `{word}`"
                            f" (--help lists: {', '.join(self.commands[' '.join(words)].subcommands)})")
                return
            return  # `catra truth: ...` (a message), `catra COMMAND --help` (a placeholder)
        self.count += 1
        self.check_args(where, words, args, inline, synopsis, [], None)

    def runs_catra(self, token):
        return os.path.basename(token) == "catra" or os.path.basename(token) in self.scripts

    @staticmethod
    def drop_redirections(args):
        out, skip = [], False
        for a in args:
            if skip:
                skip = False
            elif re.match(r"^\d*(>>?|<)(&\d+)?$", a):
                skip = not a.endswith(("&1", "&2"))
            elif not re.match(r"^\d*(>>?|<)\S", a):
                out.append(a)
        return out

    def check_args(self, where, path, args, inline, synopsis, preset, script):
        command = self.commands[" ".join(path)]
        title = command.title

        def problem(message):
            self.report(where, f"{script} ({title}): {message}" if script else f"{title}: {message}")

        given = {}  # Option -> times given
        for token in preset:
            opt = command.options.get(token.split("=", 1)[0])
            if opt:
                given[opt] = given.get(opt, 0) + 1
        preset_opts = set(given)
        positionals = list(command.positionals)
        tokens = list(args)
        if synopsis:
            tokens = [t.strip("[]()") for t in tokens]
            tokens = [t for t in tokens if t]
        i, only_positionals = 0, False
        while i < len(tokens):
            token = tokens[i]
            i += 1
            if synopsis and token == "|":
                # `run ... | repeatability ...`: the synopsis of another subcommand of the same group
                if i < len(tokens) and path and tokens[i] in self.commands[" ".join(path[:-1])].subcommands:
                    path = path[:-1] + [tokens[i]]
                    command = self.commands[" ".join(path)]
                    title = command.title
                    positionals = list(command.positionals)
                    i += 1
                continue
            if token == "...":
                continue
            if token == "--" and not only_positionals:
                only_positionals = True
                continue
            if only_positionals or not is_option(token):
                if positionals:
                    if not positionals[0][1]:
                        positionals.pop(0)
                elif not token.endswith("..."):
                    problem(f"takes no argument here: `{token}` (its --help lists "
                            f"{'no positional arguments' if not command.positionals else 'only ' + ', '.join(n for n, _ in command.positionals)})")
                continue
            name, _, inline_value = token.partition("=")
            opt = command.options.get(name)
            if opt is None:
                close = [n for n in command.options if n.startswith("--") and similar(n, name)]
                hint = f" (did you mean {close[0]}?)" if close else ""
                problem(f"no option {name}{hint}")
                if "=" not in token and i < len(tokens) and not is_option(tokens[i]) and tokens[i] != "|":
                    i += 1  # its value, most likely: not reported again as an argument
                continue
            given[opt] = given.get(opt, 0) + 1
            if opt.value_type is None:
                continue
            values = []
            if "=" in token:
                values = [inline_value]
            while i < len(tokens) and (opt.multi or not values):
                if is_option(tokens[i]) or tokens[i] in ("|", "--"):
                    break
                values.append(tokens[i])
                i += 1
            if not values:
                if not (inline and i >= len(tokens)):
                    problem(f"{name} takes a value ({opt.value_type}) and has none")
                continue
            for value in values:
                for alternative in (value.split("|") if synopsis or "|" in value else [value]):
                    self.check_value(problem, name, opt, alternative)
        if not synopsis:
            for opt, times in given.items():
                if times > 1 and opt.value_type and not opt.multi:
                    already = " (the script passes it already)" if script and opt in preset_opts else ""
                    problem(f"{opt.name} given twice{already}: catra refuses a second one")
            for opt in given:
                for other in given:
                    if other is not opt and (set(other.names) & opt.excludes) and opt.name < other.name:
                        by = f" (the script passes {other.name if other in preset_opts else opt.name})" \
                            if script and (other in preset_opts or opt in preset_opts) else ""
                        problem(f"{opt.name} and {other.name} exclude each other{by}")
                if not inline:
                    for need in opt.needs:
                        if not any(need in o.names for o in given):
                            problem(f"{opt.name} needs {need}")

    @staticmethod
    def check_value(problem, name, opt, value):
        if PLACEHOLDER.match(value) or not value:
            return
        if opt.choices and re.match(r"^[a-z0-9_.-]+$", value) and value not in opt.choices:
            problem(f"{name} takes one of {', '.join(sorted(opt.choices))}, not `{value}`")
        if opt.numeric and not NUMBER.match(value) and not re.search(r"[A-Z]", value):
            problem(f"{name} takes a number ({opt.value_type}), not `{value}`")


def similar(a, b):
    """Whether option names A and B are one edit or a swap apart, or one contains the other."""
    if a in b or b in a:
        return abs(len(a) - len(b)) <= 3
    if abs(len(a) - len(b)) > 1:
        return False
    if len(a) == len(b):
        diff = [k for k in range(len(a)) if a[k] != b[k]]
        return len(diff) == 1 or (len(diff) == 2 and a[diff[0]] == b[diff[1]] and a[diff[1]] == b[diff[0]])
    s, l = sorted((a, b), key=len)
    return any(l[:k] + l[k + 1:] == s for k in range(len(l)))


def code_block_lines(lines):
    """(line number, logical command line) of the shell code blocks of a page."""
    fence, out, current = None, [], None
    for n, line in enumerate(lines, 1):
        m = re.match(r"^\s*(```+|~~~+)\s*([\w-]*)", line)
        if m and (fence is None or m.group(1)[0] == fence[0][0] and len(m.group(1)) >= len(fence[0])):
            if current:
                out.append(current)
            current = None
            fence = (m.group(1), m.group(2).lower()) if fence is None else None
            continue
        if fence is None or fence[1] not in SHELL_FENCES:
            continue
        text = re.sub(r"^\s*[$%] ", "", line) if fence[1] in ("console", "shell-session") else line
        if current and (current[1].endswith("\\") or (line[:1].isspace() and text.strip())):
            current = (current[0], current[1].rstrip("\\").rstrip() + " " + text.strip())
            continue
        if current:
            out.append(current)
        current = (n, text.rstrip()) if text.strip() else None
    if current:
        out.append(current)
    return out


def inline_spans(lines):
    """(line number, text) of the inline code spans outside the fenced blocks (a span may cross a line break)."""
    kept, fence = [], None
    for line in lines:
        m = re.match(r"^\s*(```+|~~~+)", line)
        if m:
            fence = m.group(1) if fence is None else (None if m.group(1)[0] == fence[0] else fence)
            kept.append("")
        else:
            kept.append("" if fence else line)
    text = "\n".join(kept)
    spans = []
    for m in re.finditer(r"(?<!`)(`+)(?!`)(.+?)(?<!`)\1(?!`)", text, re.S):
        if "\n\n" in m.group(2):
            continue
        spans.append((text.count("\n", 0, m.start()) + 1, " ".join(m.group(2).split())))
    return spans


def main():
    if len(sys.argv) != 3:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    root = pathlib.Path(sys.argv[1]).resolve()
    commands = load_cli(sys.argv[2])
    checker = Checker(commands, forwarding_scripts(root, commands))
    if not commands[""].subcommands:
        checker.report(sys.argv[2], "`--help` lists no subcommands (is it CLI11's format?)")
    pages = [root / "README.md"] + sorted((root / "docs").glob("*.md"))
    for page in pages:
        lines = page.read_text(encoding="utf-8").splitlines()
        rel = page.relative_to(root)
        for n, text in code_block_lines(lines):
            checker.check_text(f"{rel}:{n}", text, inline=False)
        for n, text in inline_spans(lines):
            first = text.split(" ", 1)[0]
            if " " in text and (first == "catra" or first in WRAPPERS or re.match(r"^[A-Za-z_]\w*=", first)
                                or os.path.basename(first) in checker.scripts):
                checker.check_text(f"{rel}:{n}", text, inline=True)
    if checker.count == 0:
        checker.report(str(root), "no catra command lines found in README.md and docs/*.md")
    for p in checker.problems:
        print(p)
    print(f"{len(pages)} pages, {checker.count} command lines, {len(checker.problems)} problems")
    return 1 if checker.problems else 0


if __name__ == "__main__":
    sys.exit(main())
