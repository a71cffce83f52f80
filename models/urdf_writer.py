"""A chain written as URDF: the file ikcompare hands to other IK libraries.

The URDF describes the chain exactly as :func:`_build_programmatic` builds it:
joint ``i`` sits at distance ``length[i-1]`` along the previous link's x axis
(revolute about +z, or a slider along x), and the tip link ``tip`` is fixed at
``length[n-1]`` along the last link. Limits are the chain's, written as they are:
a joint with range [-π, π] is a ``revolute`` joint with those limits, which is
what a user would write (a library then treats ±π as a wall, not a seam).

Every moving link gets a small inertia (MuJoCo needs one), and with ``mujoco``
the file carries ``<mujoco><compiler fusestatic="false"/></mujoco>`` so that
MuJoCo keeps the fixed tip as a body.
"""

from __future__ import annotations

from xml.sax.saxutils import quoteattr

from ikcompare.models.chain import Chain
from ikcompare.models.exceptions import ChainError

#: The tip link's name in the written URDF.
TIP_LINK = "tip"


def _link(name: str, inertial: bool) -> str:
    if not inertial:
        return f"  <link name={quoteattr(name)}/>"
    return (
        f"  <link name={quoteattr(name)}>\n"
        "    <inertial>\n"
        '      <origin xyz="0 0 0"/>\n'
        '      <mass value="0.1"/>\n'
        '      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/>\n'
        "    </inertial>\n"
        "  </link>"
    )


def chain_urdf(chain: Chain, mujoco: bool = False) -> str:
    """The URDF text of ``chain`` (a preset or a chain file, in the XY plane).

    Raises:
        ChainError: ``chain`` came from a URDF: its planar sub-chain is not
            written back (the peers would need the robot's own file).
    """
    if chain.urdf is not None:
        raise ChainError(
            f"chain {chain.name!r} comes from a URDF; other IK libraries run on chains that "
            "ikcompare builds (presets and chain files), written as URDF in the XY plane",
            value=chain.name,
        )
    parts = ['<?xml version="1.0"?>', f"<robot name={quoteattr(chain.name)}>"]
    if mujoco:
        parts.append('  <mujoco><compiler fusestatic="false" discardvisual="true"/></mujoco>')
    parts.append(_link("base_link", False))
    parent, offset = "base_link", 0.0
    for i, joint in enumerate(chain.joints, start=1):
        child = f"link{i}"
        parts.append(_link(child, True))
        kind = "revolute" if joint.is_revolute else "prismatic"
        axis = "0 0 1" if joint.is_revolute else "1 0 0"
        parts.append(
            f"  <joint name={quoteattr(joint.name)} type={quoteattr(kind)}>\n"
            f"    <parent link={quoteattr(parent)}/>\n"
            f"    <child link={quoteattr(child)}/>\n"
            f'    <origin xyz="{offset!r} 0 0" rpy="0 0 0"/>\n'
            f'    <axis xyz="{axis}"/>\n'
            f'    <limit lower="{joint.lower!r}" upper="{joint.upper!r}" effort="10" '
            'velocity="10"/>\n'
            "  </joint>"
        )
        parent, offset = child, joint.length
    parts.append(_link(TIP_LINK, True))
    parts.append(
        '  <joint name="ikcompare_tip_joint" type="fixed">\n'
        f"    <parent link={quoteattr(parent)}/>\n"
        f"    <child link={quoteattr(TIP_LINK)}/>\n"
        f'    <origin xyz="{offset!r} 0 0" rpy="0 0 0"/>\n'
        "  </joint>"
    )
    parts.append("</robot>")
    return "\n".join(parts) + "\n"
