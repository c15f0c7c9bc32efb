"""Named parameter sets: the two columns of the paper's Table 1 and its three validation cases."""

from __future__ import annotations

from .parameters import Config, Field, Geometry, Media, Membrane

__all__ = ["PRESETS", "PRESET_DESCRIPTIONS"]

CELL = Config()
"""Table 1, Cell column (Kotnik & Miklavcic; Gowrishankar et al.), no field."""

VESICLE = Config(
    geometry=Geometry(R0=1.76e-5, W=1.56e-4, L=1.56e-4),
    membrane=Membrane(d0=5e-9, k=8e-19, c0=-1.36e5, e11=0.0, sigma_m=3e-7, eps_m=5.5e-12),
    media=Media(sigma_i=6e-4, sigma_o=1.2e-2, eps_i=8e-11, eps_o=8e-11),
)
"""Table 1, Vesicle column (Riske & Dimova), no field."""

CELL_CASE1 = CELL.replace(membrane=Membrane(e11=0.0), field=Field(E0=0.0))
CELL_CASE2 = CELL.replace(membrane=Membrane(e11=0.0), field=Field(E0=1.0e4))
CELL_CASE3 = CELL.replace(membrane=Membrane(e11=1.0e-10), field=Field(E0=1.0e4))

PRESETS: dict[str, Config] = {
    "cell": CELL,
    "vesicle": VESICLE,
    "cell-case1": CELL_CASE1,
    "cell-case2": CELL_CASE2,
    "cell-case3": CELL_CASE3,
}

PRESET_DESCRIPTIONS: dict[str, str] = {
    "cell": "Table 1 Cell column, E0 = 0",
    "vesicle": "Table 1 Vesicle column, E0 = 0",
    "cell-case1": "paper Case I: Cell, E0 = 0, e11 = 0 (Fig 3)",
    "cell-case2": "paper Case II: Cell, E0 = 10 kV/m, e11 = 0 (Fig 4)",
    "cell-case3": "paper Case III: Cell, E0 = 10 kV/m, e11 = 1e-10 C/m (Fig 5; known flexo defect)",
}
