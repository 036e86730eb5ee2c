"""Cross-section and B0,N mode-shape plots of a preset (as the thesis's Figures 5.3/5.4).

``python -m twm_model.reports.plots usr60 --rotor 0.125 -o out.png`` draws, for stator and rotor, the radial
cross-section (layers coloured by material, teeth hatched, polymer) above the mass-normalised mid-plane
radial profiles w, u, v of mode c, each normalised to max |w| = 1 (as Figures 5.3/5.4).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from ..physics.structure.cross_section import CrossSection
from ..physics.structure.motor import build_motor, mode_shape_grid
from ..physics.structure.presets import load_preset

_COLOURS = {
    "phosphor_bronze_544": "#c9a227",
    "aluminium_6061": "#a9b4c2",
    "pzt4": "#5b7bd5",
    "nepec_n61": "#3f5fb0",
    "ekonol_ptfe_20pct": "#d9534f",
    "ekonol_ptfe_30pct": "#b52b27",
}


def draw_section(ax, section: CrossSection, title: str = "") -> None:
    """Draw a body's r-z cross-section [mm] on ``ax``."""
    from matplotlib.patches import Polygon, Rectangle

    mm = 1e3
    for seg in section.segments:
        for lay in seg.layers:
            ax.add_patch(
                Rectangle(
                    (seg.r_in * mm, lay.z_bottom * mm),
                    (seg.r_out - seg.r_in) * mm,
                    lay.thickness * mm,
                    facecolor=_COLOURS.get(lay.material, "0.6"),
                    edgecolor="k",
                    linewidth=0.4,
                    alpha=0.55 if seg.r_out <= section.rr_inner else 1.0,
                )
            )
    for t in section.teeth:
        pts = [
            (t.r_base_in, t.z_base),
            (t.r_base_out, t.z_base),
            (t.r_tip_out, t.z_tip),
            (t.r_tip_in, t.z_tip),
        ]
        ax.add_patch(
            Polygon(
                np.array(pts) * mm,
                closed=True,
                facecolor=_COLOURS.get(t.material, "0.6"),
                edgecolor="k",
                hatch="//",
                linewidth=0.4,
            )
        )
    ax.axvline(section.rr_inner * mm, color="k", linestyle=":", linewidth=0.8)
    ax.plot(np.array(section.contact_r) * mm, [section.contact_z * mm] * 2, color="r", linewidth=2.0)
    ax.axhline(0.0, color="0.4", linewidth=0.5, linestyle="--")
    ax.set_xlim(section.r_min * mm - 1, section.rr_outer * mm + 1)
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    ax.set_xlabel("r [mm]")
    ax.set_ylabel("z [mm]")
    ax.set_title(title, fontsize=9)


def plot_preset(preset: str, rotor: str | None = None, output: str | Path = "modes.png") -> Path:
    """Draw the stator and rotor cross-sections and their B0,N radial profiles to a PNG; return its path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    p = load_preset(preset, rotor)
    m = build_motor(p)
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), gridspec_kw={"height_ratios": [1, 1.3]})
    for col, (body, section, label) in enumerate(
        (
            (m.stator, p.stator_section, f"{p.name} stator  f_R-R = {m.stator.f_rr / 1e3:.3f} kHz"),
            (m.rotor, p.rotor.section, f"rotor {p.rotor.key}  f_R-R = {m.rotor.f_rr / 1e3:.3f} kHz"),
        )
    ):
        draw_section(axes[0, col], section, label)
        g = mode_shape_grid(body, 300)
        s = np.max(np.abs(g["W"]))
        ax = axes[1, col]
        for key, style in (("W", "-"), ("U", "--"), ("V", ":")):
            ax.plot(g["r"] * 1e3, g[key] / s, style, label=key.lower())
        ax.axvspan(
            section.contact_r[0] * 1e3, section.contact_r[1] * 1e3, color="r", alpha=0.1, label="contact"
        )
        ax.set_xlim(section.r_min * 1e3 - 1, section.rr_outer * 1e3 + 1)
        ax.set_xlabel("r [mm]")
        ax.set_ylabel("mode c, normalised to max |w|")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"B0,{p.n_waves} mode shapes (mid-plane w, u, v; cf. thesis Figs 5.3/5.4)")
    fig.tight_layout()
    out = Path(output)
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m twm_model.reports.plots", description=__doc__.split("\n")[0])
    ap.add_argument("preset", help="preset name or YAML path")
    ap.add_argument("--rotor", default=None, help="rotor key of the preset's array (default: the preset's)")
    ap.add_argument("-o", "--output", default="modes.png", help="PNG file to write")
    a = ap.parse_args(argv)
    print(plot_preset(a.preset, a.rotor, a.output))
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
