"""Read the thesis's machine-readable tables shipped in ``physics/data/reference`` (importlib.resources)."""

from __future__ import annotations

import csv
import io
from functools import lru_cache
from importlib import resources

REFERENCE_FILES = (
    "materials.csv",
    "rotor_arrays_fem.csv",
    "stator_admittance_20c.csv",
    "table_4_1_measured_performance.csv",
    "table_5_4_modal_frequencies.csv",
)


def reference_bytes(name: str) -> bytes:
    """Raw bytes of one packaged reference CSV."""
    if name not in REFERENCE_FILES:
        raise KeyError(f"unknown reference table {name!r}; known: {', '.join(REFERENCE_FILES)}")
    return resources.files("twm_model.physics").joinpath("data", "reference", name).read_bytes()


@lru_cache(maxsize=None)
def reference_rows(name: str) -> tuple[dict[str, str], ...]:
    """Rows of a reference CSV as dicts of strings (``#`` comment lines skipped)."""
    text = reference_bytes(name).decode("utf-8")
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    return tuple(csv.DictReader(io.StringIO("\n".join(lines))))


def table_5_4() -> dict[tuple[str, str], dict[str, float | None]]:
    """Table 5.4 keyed by (motor, component), e.g. ("one_sided", "rotor_0.150"); floats in kHz / Hz."""
    out = {}
    for row in reference_rows("table_5_4_modal_frequencies.csv"):
        out[(row["motor"], row["component"])] = {
            k: (float(v) if v not in ("", None) else None)
            for k, v in row.items()
            if k not in ("motor", "component")
        }
    return out


def rotor_fem_khz() -> dict[tuple[str, str], float]:
    """Tables 3.2/3.3: FEM B0,9 frequency [kHz] keyed by (motor, lip height string in inches)."""
    return {
        (r["motor"], r["rotor_lip_in"]): float(r["b09_fem_khz"])
        for r in reference_rows("rotor_arrays_fem.csv")
    }


def stator_admittance() -> list[dict[str, float | str | None]]:
    """Table 3.4 rows (capacitance in nF, f_r in kHz)."""
    rows = []
    for r in reference_rows("stator_admittance_20c.csv"):
        rows.append(
            {
                "stator": r["stator"],
                "array": r["array"],
                "capacitance_nf": float(r["capacitance_nf"]),
                "f_r_khz": float(r["f_r_khz"]),
                "q_m": float(r["q_m"]) if r["q_m"] else None,
                "k_eff_pct": float(r["k_eff_pct"]) if r["k_eff_pct"] else None,
            }
        )
    return rows


def measured_q_m(stator: str) -> float:
    """The B0,N modal quality factor of a Table 3.4 stator row key (e.g. "mock_shinsei_clamped"): the harmonic
    mean over its arrays that report one (the mean loss factor 1/Q_m)."""
    qs = [r["q_m"] for r in stator_admittance() if r["stator"] == stator and r["q_m"]]
    if not qs:
        raise KeyError(f"Table 3.4 has no Q_m for {stator!r}")
    return len(qs) / sum(1.0 / q for q in qs)
