"""A Markdown fragment of docs/validation/ being written by a validation
tool: lines, the commands that made its figures, and the closing list of
those commands (shared by validate_dem.py and validate_fsi.py)."""


class Fragment:
    def __init__(self):
        self.lines = []
        self.cmds = []

    def w(self, s=""):
        self.lines.append(s)

    def command(self, argv):
        """Record a command line (shell-quoted where it needs it)."""
        self.cmds.append(" ".join(c if " " not in c and "[" not in c else "'%s'" % c for c in argv))

    def write(self, path):
        self.w("### Commands")
        self.w()
        self.w("```")
        self.lines.extend(self.cmds)
        self.w("```")
        text = "\n".join(self.lines) + "\n"
        open(path, "w").write(text)
        return text
