"""`bipedlab robots`, `bipedlab show ROBOT`, `bipedlab export ROBOT`."""

from __future__ import annotations

from enum import Enum
from pathlib import Path
from typing import Optional

import typer
from rich.table import Table

from bipedlab.cli._common import OUT_HELP, ROBOT_HELP, console, finish_run
from bipedlab.exceptions import ConfigError
from bipedlab.models import load_robot, robot_names
from bipedlab.models.summary import summarize
from bipedlab.outputs import write_text


PACKAGE_PATH_HELP = "Folder(s) searched first for a URDF's package:// meshes (a package folder or its parent; repeatable; then ROS_PACKAGE_PATH and installed packages)."


class ExportFormat(str, Enum):
    urdf = "urdf"
    mjcf = "mjcf"


def robots() -> None:
    """List the built-in robots (name, DoF, mass, height)."""
    table = Table(title="bipedlab robots")
    for col in ("name", "DoF", "actuated", "mass [kg]", "height [m]", "description"):
        table.add_column(col, overflow="fold")
    for name in robot_names():
        s = summarize(load_robot(name))
        table.add_row(name, str(s["dof"]), str(s["actuated_dof"]), f"{s['mass_kg']:.2f}", f"{s['height_m']:.3f}", s["description"][:70])
    console.print(table)


def show(
    robot: str = typer.Argument(..., help=ROBOT_HELP),
    out: Optional[Path] = typer.Option(None, "--out", help=OUT_HELP),
    report: bool = typer.Option(False, "--report", help="Also write DIR/index.html."),
    package_path: list[Path] = typer.Option([], "--package-path", help=PACKAGE_PATH_HELP),
) -> None:
    """Joints with limits, link masses, total mass, height and CoM in the nominal pose, feet, legs, warnings."""
    from bipedlab.outputs import write_metrics

    spec = load_robot(robot, package_path=package_path)
    s = summarize(spec)
    console.print(f"[bold]{spec.name}[/bold]: {spec.description}")
    jt = Table(title="joints")
    jt.add_column("joint", no_wrap=True)
    for col in ("type", "lower", "upper", "effort [N m]", "vel [rad/s]", "act."):
        jt.add_column(col, justify="right")
    for j in spec.moving_joints():
        eff = "unknown" if j.effort_limit is None else f"{j.effort_limit:g}"
        vel = "unknown" if j.velocity_limit is None else f"{j.velocity_limit:g}"
        jt.add_row(j.name, j.type.value, f"{j.lower:.3f}", f"{j.upper:.3f}", eff, vel, "yes" if j.actuated else "no")
    console.print(jt)
    lt = Table(title="links")
    lt.add_column("link")
    lt.add_column("mass [kg]", justify="right")
    for link in spec.links:
        lt.add_row(link.name, f"{link.inertial.mass:.3f}")
    console.print(lt)
    com = ", ".join(f"{c:.4f}" for c in s["com_m"])
    console.print(f"DoF {s['dof']} (actuated {s['actuated_dof']}), mass {s['mass_kg']:.3f} kg, height {s['height_m']:.3f} m, CoM [{com}] m")
    for f in s["feet"]:
        console.print(f"foot {f['name']} ({f['side'] or '?'}) on {f['link']}: {f['kind']} {f['size_m'][0] * 1000:.0f} x {f['size_m'][1] * 1000:.0f} mm")
    for side, chain in s["legs"].items():
        console.print(f"{side} leg: {' -> '.join(chain)}")
    console.print(f"trunk {s['trunk']}, IMU {s['imu'] or 'none'}")
    for w in s["warnings"]:
        console.print(f"[yellow]warning:[/yellow] {w}")
    if out is not None:
        write_metrics(out, s)
        finish_run(out, report=report)


def export(
    robot: str = typer.Argument(..., help=ROBOT_HELP),
    format: ExportFormat = typer.Option(..., "--format", help="urdf (Pinocchio) or mjcf (MuJoCo)."),
    out: Path = typer.Option(..., "--out", help="File to write."),
    package_path: list[Path] = typer.Option([], "--package-path", help=PACKAGE_PATH_HELP),
    force: bool = typer.Option(False, "--force", help="Overwrite --out if it exists."),
) -> None:
    """Write the robot as URDF or MJCF (it carries its mapping: feet, legs, trunk, IMU, pose; meshes are copied to FILE_STEM_meshes/ beside it, referred to by relative paths)."""
    from bipedlab.models.exports import bundle_meshes
    from bipedlab.models.mjcf import MjcfOptions, to_mjcf
    from bipedlab.models.urdf import to_urdf

    if out.exists() and not force:
        raise ConfigError(f"--out {out} exists; give --force to overwrite it", field="--out")
    if out.is_dir():
        raise ConfigError(f"--out {out} is a folder; give the file to write", field="--out")
    out.parent.mkdir(parents=True, exist_ok=True)
    spec = bundle_meshes(load_robot(robot, package_path=package_path), out)  # copies in <stem>_meshes/ beside the file
    folder = str(out.parent.resolve())  # mesh files are written relative to it: the export moves with its meshes
    text = to_urdf(spec, mesh_dir=folder) if format is ExportFormat.urdf else to_mjcf(spec, MjcfOptions(mesh_dir=folder))
    write_text(out, text)
    console.print(f"wrote {out}")


def register(app: typer.Typer) -> None:
    app.command("robots")(robots)
    app.command("show")(show)
    app.command("export")(export)
