"""``slt doctor``: can this machine run YADE the way slt launches it, and why each setting is what it is."""

from __future__ import annotations

import json

import click

from ..options import json_option

from ..engine.profile import ENV_VARS, YadeProfile, config_files
from ..errors import SetupError


def diagnose(profile: YadeProfile | None = None) -> dict:
    """Settings, their sources, versions and one line per problem (pure report; no exit)."""
    profile = profile or YadeProfile.load()
    problems = profile.problems()
    try:
        versions = profile.versions()
    except SetupError:
        versions = {}
    notes = list(problems)
    if profile.threads > 1:
        # From the YADE notes: on 2 threads a rerun from a saved state is not bit-identical.
        notes.append(f"threads = {profile.threads}: runs are not bit-reproducible; "
                     "set SLT_YADE_THREADS=1 unless you need the speed")
    return {
        "interpreter": profile.python,
        "pythonpath": profile.pythonpath,
        "threads": profile.threads,
        "sources": {k: profile.sources.get(k, "default") for k in ENV_VARS},
        "config_files": [str(p) for p in config_files() if p.is_file()],
        "versions": {k: versions.get(k) for k in ("yade", "h5py", "numpy", "python")},
        "env": profile.env(),
        "usable": not problems,
        "problems": problems,
        "warnings": notes,
    }


@click.command("doctor")
@json_option("Print the report as JSON.")
def doctor(as_json):
    """Check the YADE setup: interpreter, PYTHONPATH, versions, threads (exit 3 if unusable)."""
    report = diagnose()
    if as_json:
        click.echo(json.dumps(report, indent=1))
    else:
        src = report["sources"]
        v = report["versions"]
        rows = [("interpreter", report["interpreter"], src["python"]),
                ("PYTHONPATH", report["pythonpath"], src["pythonpath"]),
                ("threads", f"{report['threads']} (OMP_NUM_THREADS)", src["threads"]),
                ("YADE", v["yade"] or "-", "probe"),
                ("h5py", v["h5py"] or "-", "probe"),
                ("numpy", v["numpy"] or "-", "probe"),
                ("python", v["python"] or "-", "probe")]
        for name, value, where in rows:
            click.echo(f"{name:12s} {value}  [{where}]")
        click.echo(f"{'config':12s} {', '.join(report['config_files']) or 'none (./slt.toml, ~/.config/slt/config.toml)'}")
        click.echo(f"{'launch':12s} {report['interpreter']} script.py  (never the `yade` launcher)")
        for line in report["warnings"]:
            click.echo(f"warning: {line}")
        if report["usable"]:
            click.echo("YADE is usable")
    if not report["usable"]:
        raise SetupError(report["problems"][0])
