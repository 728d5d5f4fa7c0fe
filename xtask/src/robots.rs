//! `cargo xtask robots [--from DIR/robots.json]`: writes `robots/<id>/<id>.urdf` and
//! `robots/<id>/reach.toml` from the kinematic facts of the paper's robots.
//!
//! The URDFs are the project's own: joint origins derived from the modified-DH tables (direction
//! signs, prismatic joints along X or Z, base transform, tool frame), RoLE's authoritative joint
//! limits, the OBB colliders as `<collision><box>` in the frame each belongs to, and simple
//! visual geometry (boxes and cylinders; no vendor meshes). The reach spec holds what URDF cannot:
//! homes, boxes, obstacles, the self-collision pair list, thresholds, and for the IRB 14000 the
//! verbatim (not exactly orthonormal) base matrix.
//!
//! Run it again only when the reference numbers change; the files are committed.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result, bail};
use serde_json::Value;

type M3 = [[f64; 3]; 3];

fn mul(a: &M3, b: &M3) -> M3 {
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    r
}

fn rx(a: f64) -> M3 {
    let (s, c) = a.sin_cos();
    [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]
}

fn rz(a: f64) -> M3 {
    let (s, c) = a.sin_cos();
    [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
}

/// URDF: R = Rz(yaw) Ry(pitch) Rx(roll).
fn from_rpy(rpy: [f64; 3]) -> M3 {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

fn max_diff(a: &M3, b: &M3) -> f64 {
    let mut d: f64 = 0.0;
    for i in 0..3 {
        for j in 0..3 {
            d = d.max((a[i][j] - b[i][j]).abs());
        }
    }
    d
}

/// Roll-pitch-yaw of a rotation matrix, checked by recomposition.
fn rpy_of(r: &M3) -> Result<[f64; 3]> {
    let pitch = (-r[2][0]).clamp(-1.0, 1.0).asin();
    let rpy = if pitch.cos().abs() > 1e-9 {
        [r[2][1].atan2(r[2][2]), pitch, r[1][0].atan2(r[0][0])]
    } else if r[2][0] < 0.0 {
        // pitch = +π/2: R = Rz(y) Ry(π/2) Rx(r) depends on r − y only; take y = 0.
        [r[0][1].atan2(r[1][1]), pitch, 0.0]
    } else {
        // pitch = −π/2: depends on r + y; take y = 0.
        [(-r[0][1]).atan2(r[1][1]), pitch, 0.0]
    };
    let back = from_rpy(rpy);
    let err = max_diff(&back, r);
    if err > 1e-15 {
        bail!("rpy {rpy:?} reproduces the rotation only to {err:e}");
    }
    Ok(rpy)
}

/// Nearest rotation of a nearly orthonormal matrix (a few Gram–Schmidt-free polar iterations).
fn orthonormalise(r: &M3) -> M3 {
    let mut x = *r;
    for _ in 0..20 {
        // x ← (x + x⁻ᵀ) / 2, with x⁻ᵀ = cof(x) / det(x).
        let c = [
            [
                x[1][1] * x[2][2] - x[1][2] * x[2][1],
                x[1][2] * x[2][0] - x[1][0] * x[2][2],
                x[1][0] * x[2][1] - x[1][1] * x[2][0],
            ],
            [
                x[0][2] * x[2][1] - x[0][1] * x[2][2],
                x[0][0] * x[2][2] - x[0][2] * x[2][0],
                x[0][1] * x[2][0] - x[0][0] * x[2][1],
            ],
            [
                x[0][1] * x[1][2] - x[0][2] * x[1][1],
                x[0][2] * x[1][0] - x[0][0] * x[1][2],
                x[0][0] * x[1][1] - x[0][1] * x[1][0],
            ],
        ];
        let det = x[0][0] * c[0][0] + x[0][1] * c[0][1] + x[0][2] * c[0][2];
        for i in 0..3 {
            for j in 0..3 {
                x[i][j] = 0.5 * (x[i][j] + c[i][j] / det);
            }
        }
    }
    x
}

fn f(v: &Value) -> Result<f64> {
    v.as_f64()
        .with_context(|| format!("expected a number, got {v}"))
}

fn arr(v: &Value) -> Result<Vec<f64>> {
    v.as_array()
        .with_context(|| format!("expected an array, got {v}"))?
        .iter()
        .map(f)
        .collect()
}

fn mat4(v: &Value) -> Result<[[f64; 4]; 4]> {
    let rows = v.as_array().context("expected a 4x4 matrix")?;
    let mut m = [[0.0; 4]; 4];
    for (i, row) in rows.iter().enumerate().take(4) {
        let row = arr(row)?;
        if row.len() != 4 {
            bail!("expected a 4x4 matrix, found a row of {}", row.len());
        }
        m[i].copy_from_slice(&row);
    }
    Ok(m)
}

fn rot_of(m: &[[f64; 4]; 4]) -> M3 {
    [
        [m[0][0], m[0][1], m[0][2]],
        [m[1][0], m[1][1], m[1][2]],
        [m[2][0], m[2][1], m[2][2]],
    ]
}

/// Shortest round-trip text of an f64 (and `-0` written as `0`).
fn num(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else {
        format!("{x:?}")
    }
}

fn triple(v: [f64; 3]) -> String {
    format!("{} {} {}", num(v[0]), num(v[1]), num(v[2]))
}

/// A TOML float (always with a fraction or exponent, so TOML reads it as a float).
fn tnum(x: f64) -> String {
    if x == 0.0 {
        "0.0".into()
    } else {
        format!("{x:?}")
    }
}

fn list(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|&x| tnum(x)).collect();
    format!("[{}]", items.join(", "))
}

struct Style {
    display: &'static str,
    link_rgba: &'static str,
    joint_rgba: &'static str,
}

fn style(id: &str) -> Result<Style> {
    Ok(match id {
        "ur3" => Style {
            display: "Universal Robots UR3",
            link_rgba: "0.78 0.80 0.83 1",
            joint_rgba: "0.20 0.45 0.70 1",
        },
        "abb_irb_120" => Style {
            display: "ABB IRB 120",
            link_rgba: "0.93 0.45 0.10 1",
            joint_rgba: "0.25 0.25 0.27 1",
        },
        "abb_irb_120_linear_axis" => Style {
            display: "ABB IRB 120 on a linear axis",
            link_rgba: "0.93 0.45 0.10 1",
            joint_rgba: "0.25 0.25 0.27 1",
        },
        "abb_irb_14000_left" => Style {
            display: "ABB IRB 14000 (YuMi), left arm",
            link_rgba: "0.86 0.87 0.88 1",
            joint_rgba: "0.95 0.75 0.10 1",
        },
        "abb_irb_14000_right" => Style {
            display: "ABB IRB 14000 (YuMi), right arm",
            link_rgba: "0.86 0.87 0.88 1",
            joint_rgba: "0.95 0.75 0.10 1",
        },
        "epson_ls3_b401s" => Style {
            display: "Epson LS3-B401S (SCARA)",
            link_rgba: "0.94 0.94 0.92 1",
            joint_rgba: "0.35 0.38 0.42 1",
        },
        other => bail!("no style for robot {other}"),
    })
}

struct ColliderBox {
    name: String,
    centre: [f64; 3],
    size: [f64; 3],
}

fn box_xml(out: &mut String, tag: &str, name: Option<&str>, b: &ColliderBox, material: &str) {
    let name_attr = name.map(|n| format!(" name=\"{n}\"")).unwrap_or_default();
    let _ = writeln!(out, "    <{tag}{name_attr}>");
    let _ = writeln!(
        out,
        "      <origin xyz=\"{}\" rpy=\"0 0 0\"/>",
        triple(b.centre)
    );
    let _ = writeln!(
        out,
        "      <geometry><box size=\"{}\"/></geometry>",
        triple(b.size)
    );
    if tag == "visual" {
        let _ = writeln!(out, "      <material name=\"{material}\"/>");
    }
    let _ = writeln!(out, "    </{tag}>");
}

fn robot_files(id: &str, r: &Value) -> Result<(String, String)> {
    let st = style(id)?;
    let dof = r["dof"].as_u64().context("dof")? as usize;
    let types: Vec<&str> = r["joint_types"]
        .as_array()
        .context("joint_types")?
        .iter()
        .map(|v| v.as_str().unwrap_or("R"))
        .collect();
    let axes: Vec<&str> = r["dh_axis"]
        .as_array()
        .context("dh_axis")?
        .iter()
        .map(|v| v.as_str().unwrap_or("Z"))
        .collect();
    let direction = arr(&r["direction"])?;
    let dh = r["dh_modified"].as_array().context("dh_modified")?;
    let limits = r["joint_limits"].as_array().context("joint_limits")?;
    let urdf_joints = r["urdf_movable_joints"]
        .as_array()
        .context("urdf_movable_joints")?;
    if dh.len() != dof || limits.len() != dof || urdf_joints.len() != dof {
        bail!("{id}: inconsistent joint counts");
    }
    let t_base = mat4(&r["T_base"])?;
    let t_ee = mat4(&r["T_ee"])?;

    let joint_names: Vec<String> = urdf_joints
        .iter()
        .map(|j| j["name"].as_str().unwrap_or("joint").to_owned())
        .collect();
    let link_names: Vec<String> = urdf_joints
        .iter()
        .map(|j| j["child_link"].as_str().unwrap_or("link").to_owned())
        .collect();

    // Colliders grouped by the link that carries them.
    let mut world_boxes = Vec::new();
    let mut base_boxes = Vec::new();
    let mut link_boxes: Vec<Vec<ColliderBox>> = (0..dof).map(|_| Vec::new()).collect();
    for c in r["colliders"].as_array().context("colliders")? {
        let b = ColliderBox {
            name: c["name"].as_str().context("collider name")?.to_owned(),
            centre: arr(&c["centre"])?.try_into().ok().context("centre")?,
            size: arr(&c["size"])?.try_into().ok().context("size")?,
        };
        match c["attached_to"].as_str().context("attached_to")? {
            "world" => world_boxes.push(b),
            "base" => base_boxes.push(b),
            frame => {
                let k: usize = frame
                    .strip_prefix("frame_")
                    .and_then(|k| k.parse().ok())
                    .with_context(|| format!("collider frame {frame}"))?;
                link_boxes[k - 1].push(b);
            }
        }
    }

    let mut u = String::new();
    let _ = writeln!(u, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        u,
        "<!-- {}: written by reachlab (`cargo xtask robots`) from the kinematic numbers of the\n     \
         paper's robot model (modified DH, RoLE joint limits, OBB colliders). Joint frames are the\n     \
         modified-DH frames; collision boxes are the paper's OBBs in the frame each belongs to;\n     \
         visual geometry is reachlab's own (boxes and cylinders, no vendor meshes). -->",
        st.display
    );
    let _ = writeln!(u, "<robot name=\"{id}\">");
    let _ = writeln!(
        u,
        "  <material name=\"link\"><color rgba=\"{}\"/></material>",
        st.link_rgba
    );
    let _ = writeln!(
        u,
        "  <material name=\"joint\"><color rgba=\"{}\"/></material>",
        st.joint_rgba
    );
    let _ = writeln!(
        u,
        "  <material name=\"base\"><color rgba=\"0.30 0.31 0.33 1\"/></material>"
    );

    // world link (IRB 14000 torso boxes live here)
    let _ = writeln!(u, "  <link name=\"world\">");
    for b in &world_boxes {
        box_xml(&mut u, "visual", None, b, "base");
        box_xml(&mut u, "collision", Some(&b.name), b, "");
    }
    let _ = writeln!(u, "  </link>");

    // base
    let base_rot = rot_of(&t_base);
    let base_rpy = rpy_of(&orthonormalise(&base_rot))?;
    let _ = writeln!(u, "  <joint name=\"world_to_base\" type=\"fixed\">");
    let _ = writeln!(
        u,
        "    <origin xyz=\"{}\" rpy=\"{}\"/>",
        triple([t_base[0][3], t_base[1][3], t_base[2][3]]),
        triple(base_rpy)
    );
    let _ = writeln!(
        u,
        "    <parent link=\"world\"/>\n    <child link=\"base_link\"/>\n  </joint>"
    );
    let _ = writeln!(u, "  <link name=\"base_link\">");
    for b in &base_boxes {
        box_xml(&mut u, "visual", None, b, "base");
        box_xml(&mut u, "collision", Some(&b.name), b, "");
    }
    let _ = writeln!(u, "  </link>");

    let mut parent = "base_link".to_owned();
    for k in 0..dof {
        let row = arr(&dh[k])?;
        let (theta0, a, d, alpha) = (row[0], row[1], row[2], row[3]);
        let rot = mul(&rx(alpha), &rz(theta0));
        let rpy = rpy_of(&rot)?;
        let xyz = [a, -d * alpha.sin(), d * alpha.cos()];
        let dir = direction[k];
        let (kind, axis) = match (types[k], axes[k]) {
            ("R", _) => ("revolute", [0.0, 0.0, dir]),
            ("P", "Z") => ("prismatic", [0.0, 0.0, -dir]),
            ("P", "X") => {
                // a_prev + θ·dir: a translation along x before Rz(θ0)Tz(d), i.e. along
                // Rz(−θ0)·x̂ in the joint frame.
                let (s, c) = theta0.sin_cos();
                ("prismatic", [c * dir, -s * dir, 0.0])
            }
            (t, ax) => bail!("{id}: joint {k} has type {t} along {ax}"),
        };
        let lim = arr(&limits[k])?;
        let uj = &urdf_joints[k];
        let _ = writeln!(u, "  <joint name=\"{}\" type=\"{kind}\">", joint_names[k]);
        let _ = writeln!(
            u,
            "    <origin xyz=\"{}\" rpy=\"{}\"/>",
            triple(xyz),
            triple(rpy)
        );
        let _ = writeln!(
            u,
            "    <parent link=\"{parent}\"/>\n    <child link=\"{}\"/>",
            link_names[k]
        );
        let _ = writeln!(u, "    <axis xyz=\"{}\"/>", triple(axis));
        let _ = writeln!(
            u,
            "    <limit lower=\"{}\" upper=\"{}\" velocity=\"{}\" effort=\"{}\"/>",
            num(lim[0]),
            num(lim[1]),
            num(f(&uj["max_velocity"])?),
            num(f(&uj["effort"])?)
        );
        let _ = writeln!(u, "  </joint>");
        let _ = writeln!(u, "  <link name=\"{}\">", link_names[k]);
        // A joint housing along the joint axis, sized from the link's box.
        let boxes = &link_boxes[k];
        let reach = boxes
            .iter()
            .map(|b| b.size[0].min(b.size[1]))
            .fold(f64::INFINITY, f64::min);
        if reach.is_finite() && kind == "revolute" {
            let radius = (0.42 * reach * 1000.0).round() / 1000.0;
            let length = (1.2 * radius * 2.0 * 1000.0).round() / 1000.0;
            let _ = writeln!(
                u,
                "    <visual name=\"{}_housing\">\n      <origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>\n      \
                 <geometry><cylinder radius=\"{}\" length=\"{}\"/></geometry>\n      \
                 <material name=\"joint\"/>\n    </visual>",
                joint_names[k],
                num(radius),
                num(length)
            );
        }
        for b in boxes {
            box_xml(&mut u, "visual", None, b, "link");
            box_xml(&mut u, "collision", Some(&b.name), b, "");
        }
        let _ = writeln!(u, "  </link>");
        parent = link_names[k].clone();
    }
    let ee_rpy = rpy_of(&rot_of(&t_ee))?;
    let _ = writeln!(u, "  <joint name=\"ee\" type=\"fixed\">");
    let _ = writeln!(
        u,
        "    <origin xyz=\"{}\" rpy=\"{}\"/>",
        triple([t_ee[0][3], t_ee[1][3], t_ee[2][3]]),
        triple(ee_rpy)
    );
    let _ = writeln!(
        u,
        "    <parent link=\"{parent}\"/>\n    <child link=\"ee_link\"/>\n  </joint>"
    );
    let _ = writeln!(u, "  <link name=\"ee_link\"/>");
    let _ = writeln!(u, "</robot>");

    // The reach spec.
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Reach spec of the {}: what its URDF cannot hold. Written by `cargo xtask robots` from\n\
         # the numbers of the paper's environment code (homes, boxes, obstacle, pair list).",
        st.display
    );
    let _ = writeln!(
        s,
        "id = \"{id}\"\nname = \"{}\"\nurdf = \"{id}.urdf\"",
        st.display
    );
    let orthonormal = max_diff(&mul(&base_rot, &transpose(&base_rot)), &identity()) < 1e-12;
    if !orthonormal {
        let _ = writeln!(
            s,
            "\n# The paper's base matrix, verbatim (row-major). It is rounded to four decimals and not\n\
             # exactly orthonormal, which URDF rpy cannot express; it replaces the URDF's\n\
             # world_to_base joint so that frames, IK and collisions match the paper's code."
        );
        let rows: Vec<String> = t_base.iter().map(|row| list(row)).collect();
        let _ = writeln!(s, "base_transform = [\n  {},\n]", rows.join(",\n  "));
    }
    let names: Vec<String> = r["colliders"]
        .as_array()
        .context("colliders")?
        .iter()
        .map(|c| c["name"].as_str().unwrap_or("").to_owned())
        .collect();
    let pairs: Vec<String> = r["self_collision_pairs"]
        .as_array()
        .context("self_collision_pairs")?
        .iter()
        .map(|p| {
            let i = p[0].as_u64().unwrap_or(0) as usize;
            let j = p[1].as_u64().unwrap_or(0) as usize;
            format!("[\"{}\", \"{}\"]", names[i], names[j])
        })
        .collect();
    let _ = writeln!(
        s,
        "\n[collision]\n# Collider pairs tested for self-collision (the paper's list; no other pair is tested).\n\
         self_pairs = [\n  {},\n]",
        pairs.join(",\n  ")
    );
    for env in ["e1", "e2"] {
        let e = &r["env"][env];
        let home = arr(&e["home"])?;
        let _ = writeln!(s, "\n[{env}]");
        let _ = writeln!(
            s,
            "# {}",
            if env == "e1" {
                "E1: reach a random target, no obstacle."
            } else {
                "E2: reach a random target past a static spherical obstacle."
            }
        );
        let _ = writeln!(s, "max_episode_steps = {}", e["max_episode_steps"]);
        let _ = writeln!(
            s,
            "distance_threshold = {}",
            tnum(f(&e["distance_threshold"])?)
        );
        let _ = writeln!(s, "\n[{env}.home]");
        for (name, value) in joint_names.iter().zip(&home) {
            let _ = writeln!(s, "{name} = {}", tnum(*value));
        }
        let sb = &e["search_box"];
        let _ = writeln!(
            s,
            "\n# Where commanded tool positions may go (inclusive); centre {}, size {}.\n[{env}.search_box]\nmin = {}\nmax = {}",
            list(&arr(&sb["centre"])?),
            list(&arr(&sb["size"])?),
            list(&arr(&sb["min"])?),
            list(&arr(&sb["max"])?)
        );
        let tb = &e["target_box"];
        let _ = writeln!(
            s,
            "\n# Where targets are drawn; centre {}, size {}.\n[{env}.target_box]\nmin = {}\nmax = {}",
            list(&arr(&tb["centre"])?),
            list(&arr(&tb["size"])?),
            list(&arr(&tb["min"])?),
            list(&arr(&tb["max"])?)
        );
        let ob = &e["obstacle"];
        if !ob.is_null() {
            let _ = writeln!(
                s,
                "\n# The obstacle: a sphere, tested as the axis-aligned box the paper's code registers for\n\
                 # it (2r plus the physics engine's 2 mm margin per side).\n[{env}.obstacle]\ncentre = {}\nradius = {}\naabb_size = {}",
                list(&arr(&ob["centre"])?),
                tnum(f(&ob["sphere_radius"])?),
                list(&arr(&ob["aabb_size"])?)
            );
        }
    }
    e3_section(&mut s, &r["env"]["e2"], &joint_names)?;
    Ok((u, s))
}

/// E3, beyond the paper: E2's home, boxes and thresholds with an obstacle drawn every episode
/// (and observed) instead of E2's fixed one. Its defaults come from E2's data: centres in the box
/// spanned by E2's obstacle (placed by the paper between the home pose and the targets) and the
/// target box, inside the search box; radii from 1 to 2 times E2's.
fn e3_section(s: &mut String, e2: &Value, joint_names: &[String]) -> Result<()> {
    let home = arr(&e2["home"])?;
    let sb = &e2["search_box"];
    let tb = &e2["target_box"];
    let ob = &e2["obstacle"];
    let (sb_min, sb_max) = (arr(&sb["min"])?, arr(&sb["max"])?);
    let (tb_min, tb_max) = (arr(&tb["min"])?, arr(&tb["max"])?);
    let centre = arr(&ob["centre"])?;
    let r = f(&ob["sphere_radius"])?;
    let region_min: Vec<f64> = (0..3)
        .map(|i| centre[i].min(tb_min[i]).max(sb_min[i]))
        .collect();
    let region_max: Vec<f64> = (0..3)
        .map(|i| centre[i].max(tb_max[i]).min(sb_max[i]))
        .collect();
    let _ = writeln!(
        s,
        "\n[e3]\n# E3 (beyond the paper): reach a random target past an obstacle placed at random every\n\
         # episode and observed by the policy; E2's home, boxes and thresholds.\n\
         max_episode_steps = {}\ndistance_threshold = {}\n\
         # A failed step (a collision, an IK failure, a command outside the search box) costs this\n\
         # much reward on top of E2's. The paper's E1 and E2 charge nothing: their failures are\n\
         # truncations, bootstrapped through, so a policy is never taught to avoid the obstacle\n\
         # (trained that way, an E3 policy does no better than IK straight to the target).\n\
         failure_penalty = 1.0",
        e2["max_episode_steps"],
        tnum(f(&e2["distance_threshold"])?)
    );
    let _ = writeln!(s, "\n[e3.home]");
    for (name, value) in joint_names.iter().zip(&home) {
        let _ = writeln!(s, "{name} = {}", tnum(*value));
    }
    let _ = writeln!(
        s,
        "\n[e3.search_box]\nmin = {}\nmax = {}\n\n[e3.target_box]\nmin = {}\nmax = {}",
        list(&sb_min),
        list(&sb_max),
        list(&tb_min),
        list(&tb_max)
    );
    let _ = writeln!(
        s,
        "\n# The obstacle of each episode: a sphere with its centre uniform in `region` (the box spanned\n\
         # by E2's obstacle and the target box) and its radius uniform in `radius` (1 to 2 times E2's),\n\
         # redrawn while it would overlap the target or the robot at home. Observed: the observation\n\
         # gains its centre and radius.\n\
         [e3.random_obstacle]\nregion = {{ min = {}, max = {} }}\nradius = {}\nobserved = true",
        list(&region_min),
        list(&region_max),
        list(&[r, 2.0 * r])
    );
    Ok(())
}

fn transpose(m: &M3) -> M3 {
    let mut t = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            t[i][j] = m[j][i];
        }
    }
    t
}

fn identity() -> M3 {
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
}

/// Writes every robot's files under `out`.
pub fn generate(robots_json: &Path, out: &Path) -> Result<()> {
    let text = std::fs::read_to_string(robots_json)
        .with_context(|| format!("reading {}", robots_json.display()))?;
    let doc: Value = serde_json::from_str(&text).context("parsing robots.json")?;
    let robots = doc["robots"]
        .as_object()
        .context("robots.json has no robots")?;
    for (id, r) in robots {
        let (urdf, spec) = robot_files(id, r).with_context(|| format!("robot {id}"))?;
        let dir = out.join(id);
        std::fs::create_dir_all(&dir)?;
        std::fs::write(dir.join(format!("{id}.urdf")), urdf)?;
        std::fs::write(dir.join("reach.toml"), spec)?;
        println!("wrote {}", dir.display());
    }
    Ok(())
}
