"""How to launch YADE (ASE-style profile): interpreter, PYTHONPATH, threads.

YADE is imported as a module by Debian's own interpreter, never through the
``yade`` launcher (that one opens a Python console and an XML-RPC server on all
interfaces).  Each setting comes from, in order of precedence: an environment
variable (``SLT_YADE_PYTHON``, ``SLT_YADE_PYTHONPATH``, ``SLT_YADE_THREADS``),
the ``[yade]`` table of ``./slt.toml`` or ``~/.config/slt/config.toml``
(keys ``python``, ``pythonpath``, ``threads``), or the default.  ``sources``
records which one won, so ``slt doctor`` can say why a value is what it is.
"""

from __future__ import annotations

import glob
import json
import os
import subprocess
import sys
import tempfile
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import SetupError

DEFAULT_PYTHON = "/usr/bin/python3.11"
DEFAULT_PYTHONPATH = "/usr/lib/x86_64-linux-gnu/yade-double/py"
DEFAULT_THREADS = 1
# Searched when the default folder is missing (another architecture, another precision).
PYTHONPATH_GLOB = "/usr/lib/*/yade*/py"

ENV_VARS = {"python": "SLT_YADE_PYTHON", "pythonpath": "SLT_YADE_PYTHONPATH",
            "threads": "SLT_YADE_THREADS"}
FIX_INSTALL = "run `make setup` (or `apt-get install yade python3-h5py`)"

# The probe is a script file run like any simulation script, so the versions we
# report come from exactly the launch path the runs use (and the fake YADE can answer it).
PROBE_MARK = "SLT-PROBE "
PROBE_SCRIPT = f"""# slt-probe
import json, sys
out = {{"python": sys.version.split()[0], "executable": sys.executable}}
for name in ("numpy", "h5py"):
    try:
        out[name] = __import__(name).__version__
    except Exception as err:
        out[name + "_error"] = "%s: %s" % (type(err).__name__, err)
try:
    import yade.config
    out["yade"] = yade.config.version
except Exception as err:
    out["yade_error"] = "%s: %s" % (type(err).__name__, err)
print({PROBE_MARK!r} + json.dumps(out), flush=True)
"""

_VERSIONS_CACHE: dict[tuple, dict] = {}


def config_files(cwd: Path | None = None, home: Path | None = None) -> list[Path]:
    """Config files in precedence order (the first that sets a key wins)."""
    cwd = Path.cwd() if cwd is None else Path(cwd)
    home = Path.home() if home is None else Path(home)
    return [cwd / "slt.toml", home / ".config" / "slt" / "config.toml"]


def _read_config(path: Path) -> dict:
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except tomllib.TOMLDecodeError as err:
        raise SetupError(f"{path}: not valid TOML ({err}); fix or remove it") from err
    table = data.get("yade", {})
    if not isinstance(table, dict):
        raise SetupError(f"{path}: [yade] must be a table with keys python, pythonpath, threads")
    unknown = sorted(set(table) - set(ENV_VARS))
    if unknown:
        raise SetupError(f"{path}: unknown key yade.{unknown[0]}; known: python, pythonpath, threads")
    return table


def _discover_pythonpath() -> str | None:
    # Prefer double precision: it is what the templates are written and tested for.
    found = sorted(glob.glob(PYTHONPATH_GLOB), key=lambda p: ("yade-double" not in p, p))
    return found[0] if found else None


def _parse_threads(value, where: str) -> int:
    try:
        threads = int(value)
    except (TypeError, ValueError):
        threads = 0
    if threads < 1:
        raise SetupError(f"{where}: threads must be a positive integer, got {value!r}")
    return threads


@dataclass(frozen=True)
class YadeProfile:
    python: str = DEFAULT_PYTHON
    pythonpath: str = DEFAULT_PYTHONPATH
    threads: int = DEFAULT_THREADS
    # setting -> "default" | "discovered" | "env:<VAR>" | "config:<file>" | "argument"
    sources: dict = field(default_factory=dict, compare=False, hash=False)

    @classmethod
    def load(cls, environ: dict | None = None, cwd: Path | None = None,
             home: Path | None = None) -> "YadeProfile":
        environ = os.environ if environ is None else environ
        values: dict = {}
        sources: dict = {}
        for key, var in ENV_VARS.items():
            if environ.get(var):
                values[key], sources[key] = environ[var], f"env:{var}"
        for path in config_files(cwd, home):
            if path.is_file():
                for key, value in _read_config(path).items():
                    if key not in values:
                        values[key], sources[key] = value, f"config:{path}"
        if "python" not in values:
            values["python"], sources["python"] = DEFAULT_PYTHON, "default"
        if "pythonpath" not in values:
            values["pythonpath"], sources["pythonpath"] = DEFAULT_PYTHONPATH, "default"
            if not Path(DEFAULT_PYTHONPATH).is_dir():
                found = _discover_pythonpath()
                if found:
                    values["pythonpath"], sources["pythonpath"] = found, "discovered"
        if "threads" not in values:
            values["threads"], sources["threads"] = DEFAULT_THREADS, "default"
        threads = _parse_threads(values["threads"], sources["threads"])
        return cls(python=str(values["python"]), pythonpath=str(values["pythonpath"]),
                   threads=threads, sources=sources)

    # -- launching ---------------------------------------------------------------------------
    def command(self, script: str | os.PathLike) -> list[str]:
        return [self.python, str(script)]

    def env(self) -> dict:
        """A minimal, clean environment: nothing of the venv leaks into Debian's interpreter."""
        return {
            "PATH": _clean_path(os.environ.get("PATH", "")),
            "HOME": os.environ.get("HOME", "/tmp"),
            "LANG": os.environ.get("LANG", "C.UTF-8"),
            "PYTHONPATH": self.pythonpath,
            # Without it YADE takes every core; on one thread reruns are bit-identical.
            "OMP_NUM_THREADS": str(self.threads),
        }

    # -- checking ----------------------------------------------------------------------------
    def problems(self) -> list[str]:
        """Each missing piece as one line saying what to do; empty when YADE is usable."""
        out = []
        python = Path(self.python)
        if not python.is_file() or not os.access(python, os.X_OK):
            out.append(f"interpreter {self.python} not found ({self.sources.get('python', '?')}); "
                       f"{FIX_INSTALL} or set SLT_YADE_PYTHON")
            return out
        if not Path(self.pythonpath, "yade").exists():
            out.append(f"no yade package in PYTHONPATH {self.pythonpath} "
                       f"({self.sources.get('pythonpath', '?')}); {FIX_INSTALL} "
                       "or set SLT_YADE_PYTHONPATH")
            return out
        try:
            versions = self.versions()
        except SetupError as err:
            return [str(err)]
        for name, fix in (("yade", FIX_INSTALL),
                          ("h5py", "run `apt-get install python3-h5py`"),
                          ("numpy", "run `apt-get install python3-numpy`")):
            if name + "_error" in versions or name not in versions:
                why = versions.get(name + "_error", "not importable")
                out.append(f"{self.python} cannot import {name} ({why}); {fix}")
        return out

    def check(self) -> None:
        problems = self.problems()
        if problems:
            raise SetupError(problems[0])

    def versions(self, timeout: float = 120.0) -> dict:
        """YADE, h5py, numpy versions of this interpreter (one probe run, cached per setup)."""
        cache_key = (self.python, self.pythonpath, self.threads)
        if cache_key in _VERSIONS_CACHE:
            return dict(_VERSIONS_CACHE[cache_key])
        with tempfile.TemporaryDirectory(prefix="slt-probe-") as tmp:
            script = Path(tmp, "probe.py")
            script.write_text(PROBE_SCRIPT)
            try:
                proc = subprocess.run(self.command(script), env=self.env(), cwd=tmp,
                                      capture_output=True, text=True, timeout=timeout,
                                      stdin=subprocess.DEVNULL)
            except OSError as err:  # missing, not executable, not an interpreter
                raise SetupError(f"cannot start interpreter {self.python} ({err.strerror}); "
                                 f"{FIX_INSTALL} or set SLT_YADE_PYTHON") from err
            except subprocess.TimeoutExpired as err:
                raise SetupError(f"{self.python} did not answer the version probe in "
                                 f"{timeout:.0f} s; check the YADE install") from err
        for line in proc.stdout.splitlines():
            if line.startswith(PROBE_MARK):
                versions = json.loads(line[len(PROBE_MARK):])
                break
        else:
            tail = (proc.stderr.strip().splitlines() or ["no output"])[-1]
            raise SetupError(f"{self.python} failed the version probe (exit {proc.returncode}: "
                             f"{tail}); {FIX_INSTALL} or set SLT_YADE_PYTHON")
        _VERSIONS_CACHE[cache_key] = versions
        return dict(versions)


def _clean_path(path: str) -> str:
    """PATH without the venv's bin folder (a bare `python3` there would be the venv's)."""
    venvs = {p for p in (os.environ.get("VIRTUAL_ENV"), sys.prefix if sys.prefix != sys.base_prefix
                         else None) if p}
    keep = [p for p in path.split(os.pathsep)
            if p and not any(Path(p).resolve().is_relative_to(Path(v).resolve()) for v in venvs)]
    return os.pathsep.join(keep) or "/usr/local/bin:/usr/bin:/bin"


def default_profile() -> YadeProfile:
    """The profile from the current environment and config files (read on each call)."""
    return YadeProfile.load()
