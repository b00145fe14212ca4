"""`cmake --install` into a fresh prefix: the program, the plot scripts, campaigns and scenes, docs, LICENSE and
CITATION.cff under share/rubble, and the Python package importable from the prefix's site folder."""
import glob
import os
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(__file__))
from common import tmpdir, main  # noqa: E402

BUILD = os.environ["RUBBLE_BUILD_DIR"]
PREFIX = tmpdir("rubble-prefix-")


def test_install():
    subprocess.run(["cmake", "--install", BUILD, "--prefix", PREFIX], check=True, capture_output=True)
    share = os.path.join(PREFIX, "share", "rubble")
    for rel in ("campaigns/quick.yaml", "campaigns/ballouz2014.yaml", "campaigns/scenes/headon.yaml",
                "docs/method.md", "docs/show.md", "docs/python.md", "plots/plot_show.py", "plots/report_html.py",
                "LICENSE", "CITATION.cff", "README.md", "python/rubble/__init__.py", "python/pyproject.toml"):
        assert os.path.isfile(os.path.join(share, rel)), rel
    assert os.access(os.path.join(PREFIX, "bin", "rubble"), os.X_OK)
    site = glob.glob(os.path.join(PREFIX, "lib", "python3*", "*-packages"))
    assert len(site) == 1, site
    out = subprocess.run([sys.executable, "-c", "import rubble; print(rubble.__file__)"], capture_output=True,
                         text=True, check=True, env=dict(os.environ, PYTHONPATH=site[0]), cwd=PREFIX)
    assert out.stdout.strip().startswith(site[0]), out.stdout
    # The installed program runs from the prefix (its campaigns parse).
    dry = subprocess.run([os.path.join(PREFIX, "bin", "rubble"), "run", os.path.join(share, "campaigns/quick.yaml"),
                          "--db", os.path.join(PREFIX, "none.sqlite"), "--dry-run"], capture_output=True, text=True)
    assert dry.returncode == 0 and "96 cases" in dry.stdout, dry.stdout + dry.stderr


def test_pip_offline():
    # `pip install --no-build-isolation ./python` works with no index (setuptools from the system).
    if subprocess.run([sys.executable, "-m", "pip", "--version"], capture_output=True).returncode != 0:
        print("pip not installed for this interpreter: the pip check is left out")
        return
    src = os.path.join(tmpdir("rubble-pip-"), "python")  # a copy: pip builds in place
    shutil.copytree(os.path.join(os.environ["RUBBLE_SOURCE_DIR"], "python"), src,
                    ignore=shutil.ignore_patterns("__pycache__"))
    target = tmpdir("rubble-pip-target-")
    p = subprocess.run([sys.executable, "-m", "pip", "install", "--no-build-isolation", "--no-deps", "--no-index",
                        "--target", target, src], capture_output=True, text=True)
    assert p.returncode == 0, p.stdout + p.stderr
    assert os.path.isfile(os.path.join(target, "rubble", "__init__.py"))


main([test_install, test_pip_offline])
