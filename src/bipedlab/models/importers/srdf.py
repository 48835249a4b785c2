"""Rotor inertia from an SRDF: what a URDF cannot say about a geared joint.

A URDF has no field for a motor's rotor inertia reflected through its gear (MuJoCo's
``armature``), yet for a geared humanoid it is often larger than the link's own inertia about the
joint (Talos's ankle: 0.1 against 0.01 kg m^2). Pinocchio's convention carries it in the SRDF
beside the URDF (``pinocchio.loadRotorParameters``):

    <rotor_params><joint name="..." mass="ROTOR_INERTIA" gear_ratio="N"/></rotor_params>

and the reflected inertia is ``ROTOR_INERTIA * N**2`` (what Pinocchio puts in ``model.armature``).
:func:`with_rotor_params` applies it where the URDF's joint has no armature of its own.
"""

from __future__ import annotations

import dataclasses
import xml.etree.ElementTree as ET
from pathlib import Path

from bipedlab.models.importers.raw import RawRobot


def find_srdf(urdf: Path, robot_name: str) -> Path | None:
    """An SRDF of the same ``<robot name>`` beside the URDF or in ``../srdf/`` (the ROS description-package layout)."""
    for folder in (urdf.parent, urdf.parent.parent / "srdf"):
        for p in sorted(folder.glob("*.srdf")) if folder.is_dir() else ():
            try:
                root = ET.parse(p).getroot()
            except (ET.ParseError, OSError):
                continue
            if root.tag == "robot" and root.get("name") == robot_name:
                return p
    return None


def rotor_armature(srdf: Path) -> dict[str, tuple[float, float]]:
    """joint name -> (armature [kg m^2] = rotor inertia x gear ratio^2, gear ratio) from the SRDF's ``<rotor_params>``."""
    out: dict[str, tuple[float, float]] = {}
    for el in ET.parse(srdf).getroot().iter("rotor_params"):
        for j in el.findall("joint"):
            try:
                inertia, ratio = float(j.get("mass", "0")), float(j.get("gear_ratio", "1"))
            except ValueError:
                continue
            if inertia > 0 and ratio > 0 and inertia * ratio**2 < 1e3:
                out[j.get("name", "")] = (inertia * ratio**2, ratio)
    return out


def with_rotor_params(raw: RawRobot, urdf: Path) -> RawRobot:
    """``raw`` with the armature (and gear ratio) of its SRDF's rotor parameters, where a joint has none."""
    srdf = find_srdf(urdf, raw.name)
    rotor = rotor_armature(srdf) if srdf is not None else {}
    if not rotor:
        return raw
    raw.joints = [dataclasses.replace(j, armature=rotor[j.name][0], gear_ratio=j.gear_ratio or rotor[j.name][1])
                  if j.name in rotor and j.moving and not j.armature else j for j in raw.joints]
    raw.notes = {**raw.notes, "armature": f"rotor inertia x gear ratio^2 from {srdf.name} <rotor_params> ({len(rotor)} joints)"}
    return raw
