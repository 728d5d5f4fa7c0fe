#!/usr/bin/env python3
"""Writes reachlab's test robots (URDFs and the mesh files of the mesh-only arm).

Run from the repository root: `python3 tests/robots/generate.py`. The files are committed; run it
again only to change a robot. Kinematic numbers are the makers' published parameters; the
collision geometry is our own (simple shapes, or generated low-poly meshes).
"""
import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
PI = math.pi


def write(path, text):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(text)


# --- Franka Emika Panda (7 dof, offset joints) ----------------------------------------------
# Joint origins and limits: Franka's published kinematics (modified DH: d1 = 0.333, d3 = 0.316,
# a4 = 0.0825, a5 = -0.0825, d5 = 0.384, a7 = 0.088, flange 0.107). A hand with two fingers (one
# a mimic of the other) makes the tree branch: the tip must be named (`panda_hand_tcp`).
def panda():
    joints = [
        # name, xyz, rpy, lower, upper
        ("panda_joint1", (0, 0, 0.333), (0, 0, 0), -2.8973, 2.8973),
        ("panda_joint2", (0, 0, 0), (-PI / 2, 0, 0), -1.7628, 1.7628),
        ("panda_joint3", (0, -0.316, 0), (PI / 2, 0, 0), -2.8973, 2.8973),
        ("panda_joint4", (0.0825, 0, 0), (PI / 2, 0, 0), -3.0718, -0.0698),
        ("panda_joint5", (-0.0825, 0.384, 0), (-PI / 2, 0, 0), -2.8973, 2.8973),
        ("panda_joint6", (0, 0, 0), (PI / 2, 0, 0), -0.0175, 3.7525),
        ("panda_joint7", (0.088, 0, 0), (PI / 2, 0, 0), -2.8973, 2.8973),
    ]
    # Per link: collision shapes (origin xyz, rpy, geometry XML), our own approximations.
    shapes = {
        "panda_link0": [((-0.04, 0, 0.05), (0, 0, 0), '<box size="0.23 0.2 0.1"/>')],
        "panda_link1": [((0, 0, -0.1915), (0, 0, 0), '<cylinder radius="0.06" length="0.283"/>')],
        "panda_link2": [((0, -0.0675, 0), (PI / 2, 0, 0), '<capsule radius="0.06" length="0.12"/>')],
        "panda_link3": [((0.04, 0.03, -0.07), (0, 0, 0), '<cylinder radius="0.06" length="0.15"/>')],
        "panda_link4": [((-0.04, 0.06, 0.0), (PI / 2, 0, 0), '<capsule radius="0.06" length="0.1"/>')],
        "panda_link5": [((0, 0.04, -0.17), (0, 0, 0), '<cylinder radius="0.055" length="0.22"/>'),
                        ((0, 0.08, -0.03), (0, 0, 0), '<sphere radius="0.05"/>')],
        "panda_link6": [((0.04, 0, 0), (0, 0, 0), '<box size="0.14 0.1 0.1"/>')],
        "panda_link7": [((0, 0, 0.08), (0, 0, 0), '<cylinder radius="0.045" length="0.05"/>')],
        "panda_hand": [((0, 0, 0.04), (0, 0, 0), '<box size="0.05 0.2 0.08"/>')],
        "panda_leftfinger": [((0, 0.01, 0.03), (0, 0, 0), '<box size="0.02 0.02 0.05"/>')],
        "panda_rightfinger": [((0, -0.01, 0.03), (0, 0, 0), '<box size="0.02 0.02 0.05"/>')],
    }

    def link(name):
        out = [f'  <link name="{name}">']
        for xyz, rpy, geom in shapes.get(name, []):
            o = f'<origin xyz="{xyz[0]} {xyz[1]} {xyz[2]}" rpy="{rpy[0]} {rpy[1]} {rpy[2]}"/>'
            out.append(f"    <collision>{o}<geometry>{geom}</geometry></collision>")
            out.append(f"    <visual>{o}<geometry>{geom}</geometry></visual>")
        out.append("  </link>")
        return "\n".join(out)

    parts = ['<?xml version="1.0"?>',
             "<!-- Franka Emika Panda: Franka's published kinematics and joint limits; simple",
             "     collision shapes of reachlab's own. Written by tests/robots/generate.py. -->",
             '<robot name="panda">', link("panda_link0")]
    parent = "panda_link0"
    for i, (name, xyz, rpy, lo, hi) in enumerate(joints, start=1):
        child = f"panda_link{i}"
        parts.append(f'  <joint name="{name}" type="revolute">')
        parts.append(f'    <origin xyz="{xyz[0]} {xyz[1]} {xyz[2]}" rpy="{rpy[0]} {rpy[1]} {rpy[2]}"/>')
        parts.append(f'    <parent link="{parent}"/><child link="{child}"/>')
        parts.append('    <axis xyz="0 0 1"/>')
        parts.append(f'    <limit lower="{lo}" upper="{hi}" velocity="2.175" effort="87"/>')
        parts.append("  </joint>")
        parts.append(link(child))
        parent = child
    parts += [
        '  <joint name="panda_joint8" type="fixed"><origin xyz="0 0 0.107" rpy="0 0 0"/>',
        '    <parent link="panda_link7"/><child link="panda_link8"/></joint>',
        link("panda_link8"),
        f'  <joint name="panda_hand_joint" type="fixed"><origin xyz="0 0 0" rpy="0 0 {-PI / 4}"/>',
        '    <parent link="panda_link8"/><child link="panda_hand"/></joint>',
        link("panda_hand"),
        '  <joint name="panda_hand_tcp_joint" type="fixed"><origin xyz="0 0 0.1034" rpy="0 0 0"/>',
        '    <parent link="panda_hand"/><child link="panda_hand_tcp"/></joint>',
        link("panda_hand_tcp"),
        '  <joint name="panda_finger_joint1" type="prismatic"><origin xyz="0 0 0.0584" rpy="0 0 0"/>',
        '    <parent link="panda_hand"/><child link="panda_leftfinger"/><axis xyz="0 1 0"/>',
        '    <limit lower="0" upper="0.04" velocity="0.2" effort="100"/></joint>',
        link("panda_leftfinger"),
        '  <joint name="panda_finger_joint2" type="prismatic"><origin xyz="0 0 0.0584" rpy="0 0 0"/>',
        '    <parent link="panda_hand"/><child link="panda_rightfinger"/><axis xyz="0 -1 0"/>',
        '    <limit lower="0" upper="0.04" velocity="0.2" effort="100"/>',
        '    <mimic joint="panda_finger_joint1"/></joint>',
        link("panda_rightfinger"),
        "</robot>", ""]
    write(os.path.join(HERE, "panda", "panda.urdf"), "\n".join(parts))


# --- A UR5e-like 6-dof arm whose collision geometry is meshes only -----------------------------
# Universal Robots' published DH for the UR5e: d1 = 0.1625, a2 = -0.425, a3 = -0.3922,
# d4 = 0.1333, d5 = 0.0997, d6 = 0.0996. Each link's mesh is a generated low-poly cylinder
# from its joint to the next (binary STL, ASCII STL and OBJ, named by package:// and by relative
# paths).
def cylinder_triangles(p0, p1, r, n=10):
    ax = [p1[i] - p0[i] for i in range(3)]
    length = math.sqrt(sum(a * a for a in ax))
    if length < 1e-9:
        ax, length = [0, 0, 1], 0.0
        p1 = [p0[0], p0[1], p0[2] + 2 * r]
        p0 = [p0[0], p0[1], p0[2] - 2 * r]
        ax = [0, 0, 1]
    else:
        ax = [a / length for a in ax]
    helper = [1, 0, 0] if abs(ax[0]) < 0.9 else [0, 1, 0]
    u = [ax[1] * helper[2] - ax[2] * helper[1], ax[2] * helper[0] - ax[0] * helper[2],
         ax[0] * helper[1] - ax[1] * helper[0]]
    un = math.sqrt(sum(a * a for a in u))
    u = [a / un for a in u]
    v = [ax[1] * u[2] - ax[2] * u[1], ax[2] * u[0] - ax[0] * u[2], ax[0] * u[1] - ax[1] * u[0]]

    def ring(c, k):
        a = 2 * PI * k / n
        return tuple(c[i] + r * (math.cos(a) * u[i] + math.sin(a) * v[i]) for i in range(3))

    tris = []
    for k in range(n):
        a0, a1 = ring(p0, k), ring(p0, k + 1)
        b0, b1 = ring(p1, k), ring(p1, k + 1)
        tris += [(a0, a1, b1), (a0, b1, b0), (tuple(p0), a1, a0), (tuple(p1), b0, b1)]
    return tris


def binary_stl(tris):
    out = bytearray(b"reachlab test mesh".ljust(80, b" "))
    out += struct.pack("<I", len(tris))
    for t in tris:
        out += struct.pack("<3f", 0, 0, 0)
        for p in t:
            out += struct.pack("<3f", *p)
        out += b"\0\0"
    return bytes(out)


def ascii_stl(tris):
    lines = ["solid reachlab"]
    for t in tris:
        lines += ["  facet normal 0 0 0", "    outer loop"]
        lines += [f"      vertex {p[0]:.6f} {p[1]:.6f} {p[2]:.6f}" for p in t]
        lines += ["    endloop", "  endfacet"]
    lines.append("endsolid reachlab")
    return "\n".join(lines) + "\n"


def obj(tris):
    lines = ["# reachlab test mesh"]
    for t in tris:
        lines += [f"v {p[0]:.6f} {p[1]:.6f} {p[2]:.6f}" for p in t]
    for k in range(len(tris)):
        lines.append(f"f {3 * k + 1} {3 * k + 2} {3 * k + 3}")
    return "\n".join(lines) + "\n"


def mesh_arm():
    d1, a2, a3, d4, d5, d6 = 0.1625, -0.425, -0.3922, 0.1333, 0.0997, 0.0996
    joints = [
        ("shoulder_pan_joint", (0, 0, d1), (0, 0, 0)),
        ("shoulder_lift_joint", (0, 0, 0), (PI / 2, 0, 0)),
        ("elbow_joint", (a2, 0, 0), (0, 0, 0)),
        ("wrist_1_joint", (a3, 0, d4), (0, 0, 0)),
        ("wrist_2_joint", (0, -d5, 0), (PI / 2, 0, 0)),
        ("wrist_3_joint", (0, d6, 0), (-PI / 2, 0, 0)),
    ]
    links = ["base_link", "shoulder_link", "upper_arm_link", "forearm_link", "wrist_1_link",
             "wrist_2_link", "wrist_3_link"]
    radius = [0.07, 0.06, 0.055, 0.045, 0.04, 0.04, 0.035]
    # Mesh of each link: from its origin towards the next joint (the last: a flange disc).
    spans = [((0, 0, 0), (0, 0, d1 - 0.03))]
    for i in range(1, 7):
        nxt = joints[i][1] if i < 6 else (0, 0, 0.02)
        if i == 1:
            spans.append(((0, 0, -0.06), (0, 0, 0.06)))
        else:
            shrink = 0.8
            spans.append(((0, 0, 0), tuple(shrink * c for c in nxt)))
    formats = ["stl", "stl_ascii", "obj", "stl", "stl_ascii", "obj", "stl"]
    meshes = {}
    for name, (p0, p1), r, fmt in zip(links, spans, radius, formats):
        tris = cylinder_triangles(list(p0), list(p1), r)
        if fmt == "stl":
            fname = f"{name}.stl"
            data = binary_stl(tris)
            os.makedirs(os.path.join(HERE, "mesh_arm", "meshes"), exist_ok=True)
            open(os.path.join(HERE, "mesh_arm", "meshes", fname), "wb").write(data)
        elif fmt == "stl_ascii":
            fname = f"{name}.STL"
            write(os.path.join(HERE, "mesh_arm", "meshes", fname), ascii_stl(tris))
        else:
            fname = f"{name}.obj"
            write(os.path.join(HERE, "mesh_arm", "meshes", fname), obj(tris))
        # Half the links by package:// (the package is the robot's folder), half relative.
        meshes[name] = (f"package://mesh_arm/meshes/{fname}" if len(meshes) % 2 == 0
                        else f"meshes/{fname}")

    def link(name):
        m = f'<mesh filename="{meshes[name]}"/>'
        return (f'  <link name="{name}">\n    <collision><geometry>{m}</geometry></collision>\n'
                f'    <visual><geometry>{m}</geometry></visual>\n  </link>')

    parts = ['<?xml version="1.0"?>',
             "<!-- A UR5e-like arm: Universal Robots' published DH parameters of the UR5e; its",
             "     collision geometry is meshes only (generated by tests/robots/generate.py). -->",
             '<robot name="mesh_arm">', link("base_link")]
    for i, (name, xyz, rpy) in enumerate(joints):
        parts += [
            f'  <joint name="{name}" type="revolute">',
            f'    <origin xyz="{xyz[0]} {xyz[1]} {xyz[2]}" rpy="{rpy[0]} {rpy[1]} {rpy[2]}"/>',
            f'    <parent link="{links[i]}"/><child link="{links[i + 1]}"/>',
            '    <axis xyz="0 0 1"/>',
            f'    <limit lower="{-2 * PI}" upper="{2 * PI}" velocity="3.14" effort="150"/>',
            "  </joint>",
            link(links[i + 1]),
        ]
    parts += [
        '  <joint name="flange" type="fixed"><origin xyz="0 0 0" rpy="0 0 0"/>',
        '    <parent link="wrist_3_link"/><child link="tool0"/></joint>',
        '  <link name="tool0"/>', "</robot>", ""]
    write(os.path.join(HERE, "mesh_arm", "mesh_arm.urdf"), "\n".join(parts))


# --- A 3-dof planar arm --------------------------------------------------------------------
# Three revolute joints about parallel vertical axes (0.30, 0.25 and 0.15 m links); the last is
# `continuous`. Its tool never leaves a horizontal plane.
def planar():
    lengths = [0.30, 0.25, 0.15]
    parts = ['<?xml version="1.0"?>',
             "<!-- A 3-dof planar arm (parallel vertical axes; the last joint continuous).",
             "     Written by tests/robots/generate.py. -->",
             '<robot name="planar3">',
             '  <link name="base"><collision><origin xyz="0 0 0.05" rpy="0 0 0"/>'
             '<geometry><cylinder radius="0.08" length="0.1"/></geometry></collision></link>']
    parent, z = "base", 0.1
    for i, length in enumerate(lengths, start=1):
        kind = "continuous" if i == 3 else "revolute"
        offset = (0, 0, z) if i == 1 else (lengths[i - 2], 0, 0.0)
        parts += [
            f'  <joint name="joint_{i}" type="{kind}">',
            f'    <origin xyz="{offset[0]} {offset[1]} {offset[2]}" rpy="0 0 0"/>',
            f'    <parent link="{parent}"/><child link="link_{i}"/>',
            '    <axis xyz="0 0 1"/>',
            '    <limit lower="-2.6" upper="2.6" velocity="2" effort="10"/>' if kind == "revolute"
            else '    <limit velocity="2" effort="10"/>',
            "  </joint>",
            f'  <link name="link_{i}"><collision><origin xyz="{length / 2} 0 {0.03 * i}" rpy="0 0 0"/>'
            f'<geometry><box size="{length} 0.05 0.03"/></geometry></collision></link>',
        ]
        parent = f"link_{i}"
    parts += [
        f'  <joint name="tool_joint" type="fixed"><origin xyz="{lengths[2]} 0 0" rpy="0 0 0"/>',
        '    <parent link="link_3"/><child link="tool"/></joint>',
        '  <link name="tool"/>', "</robot>", ""]
    write(os.path.join(HERE, "planar3", "planar3.urdf"), "\n".join(parts))


if __name__ == "__main__":
    panda()
    mesh_arm()
    planar()
