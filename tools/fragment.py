"""A Markdown fragment of docs/validation/ being written by a validation
tool: lines, the commands that made its figures, and the closing list of
those commands (shared by validate_dem.py and validate_fsi.py); and the
acceptance targets it checked, one row each, into NAME.targets.tsv beside
it, which tools/validate.sh puts at the top of docs/validation.md."""
import os


def subplots(*args, **kw):
    """matplotlib's subplots, off screen (the pages are made without a display)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt.subplots(*args, **kw)


def label_axes(ax, xlabel, ylabel, title, legend_size=7, ncol=1):
    """The labels, title, light grid and legend every page plot has."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=legend_size, ncol=ncol)


class Fragment:
    def __init__(self):
        self.lines = []
        self.cmds = []
        self.targets = []

    def target(self, what, goal, figure, status):
        """One acceptance target: what is checked, the target, the figure
        obtained, and "met", "NOT met" or why there is none ("not run", ...)."""
        self.targets.append((what, goal, figure, status))

    def w(self, s=""):
        self.lines.append(s)

    def command(self, argv):
        """Record a command line (shell-quoted where it needs it), once."""
        line = " ".join(c if " " not in c and "[" not in c else "'%s'" % c for c in argv)
        if line not in self.cmds:
            self.cmds.append(line)

    def figure(self, fig, img_dir, png, alt):
        """Save a matplotlib figure as img_dir/png, close it, and put it on the
        page (docs/img/ beside docs/validation.md)."""
        import matplotlib.pyplot as plt
        fig.tight_layout()
        fig.savefig(os.path.join(img_dir, png), dpi=90)
        plt.close(fig)
        self.w("![%s](img/%s)" % (alt, png))
        self.w()

    def write(self, path):
        self.w("### Commands")
        self.w()
        self.w("```")
        self.lines.extend(self.cmds)
        self.w("```")
        text = "\n".join(self.lines) + "\n"
        open(path, "w").write(text)
        with open(path[:-3] + ".targets.tsv", "w") as f:
            for row in self.targets:
                f.write("\t".join(str(c).replace("\t", " ") for c in row) + "\n")
        return text
