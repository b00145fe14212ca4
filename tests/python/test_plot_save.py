"""analysis/plots/plot_common.save: a full disk (here a file size limit, EFBIG) leaves no half-written figure and
one line naming the file, exit 1; all-NaN data draws without numpy's warnings on stderr."""
import os
import subprocess
import sys
import tempfile

SRC = os.environ.get("RUBBLE_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))

SNIPPET = r"""
import sys
sys.path.insert(0, {plots!r})
import numpy as np
import plot_common
fig, ax = plot_common.plt.subplots()
ax.plot(np.random.default_rng(1).random(20000), ".")   # a PNG of well over 64 kB
np.nanmin(np.array([np.nan, np.nan]))                  # the All-NaN reduction the figures do
plot_common.save(fig, {path!r})
"""


def run(path, limit_bytes):
    import resource
    import signal

    def limit():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write past the limit fails with EFBIG, no signal
        if limit_bytes:
            resource.setrlimit(resource.RLIMIT_FSIZE, (limit_bytes, limit_bytes))

    code = SNIPPET.format(plots=os.path.join(SRC, "analysis", "plots"), path=path)
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, preexec_fn=limit)


def main():
    try:
        import matplotlib  # noqa: F401
        import numpy  # noqa: F401
    except ImportError:
        sys.exit(77)
    with tempfile.TemporaryDirectory() as tmp:
        ok = run(os.path.join(tmp, "ok.png"), 0)
        assert ok.returncode == 0, ok.stderr
        assert all(os.path.getsize(os.path.join(tmp, f"ok.{e}")) > 0 for e in ("png", "pdf", "svg"))
        assert "All-NaN" not in ok.stderr and "RuntimeWarning" not in ok.stderr, ok.stderr
        full = run(os.path.join(tmp, "full.png"), 64 * 1024)
        assert full.returncode == 1, (full.returncode, full.stderr)
        lines = [ln for ln in full.stderr.splitlines() if ln.strip()]
        assert len(lines) == 1 and lines[0].startswith("error: ") and "full.png" in lines[0], full.stderr
        assert "Traceback" not in full.stderr, full.stderr
        left = [f for f in os.listdir(tmp) if f.startswith("full") or f.startswith(".full")]
        assert not left, left  # nothing half-written, no temporary left
    print("ok")


if __name__ == "__main__":
    main()
