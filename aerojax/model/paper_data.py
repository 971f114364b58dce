"""The paper's published numbers, in ONE place (the paper's Table 2 and §3.1).

Eskandary, Dardel, Pashaei, Moosavi, Acta Astronautica 70 (2012) 6–22. Used by the CLI
(``aerojax table2``), the tests and the notebooks; never computed by aerojax itself.
"""

#: Mode combinations of Table 2, (flap, torsion, lag), in the paper's order.
TABLE2_MODES: tuple[tuple[int, int, int], ...] = (
    (2, 1, 1), (2, 2, 1), (3, 2, 2), (4, 2, 2), (4, 3, 2), (5, 3, 3),
)

#: Table 2 flutter speeds U_F [m/s]: ``TABLE2_FLUTTER[case][modes]``.
TABLE2_FLUTTER: dict[int, dict[tuple[int, int, int], float]] = {
    1: dict(zip(TABLE2_MODES, (100.922, 102.246, 102.268, 102.271, 102.378, 102.378))),
    2: dict(zip(TABLE2_MODES, (100.947, 100.902, 100.921, 100.924, 100.926, 100.926))),
}

#: Table 2 divergence speeds U_D [m/s]: ``TABLE2_DIVERGENCE[case][modes]`` (the same for
#: every mode combination: strip-theory divergence is torsional).
TABLE2_DIVERGENCE: dict[int, dict[tuple[int, int, int], float]] = {
    1: dict.fromkeys(TABLE2_MODES, 205.144),
    2: dict.fromkeys(TABLE2_MODES, 123.666),
}

#: Case-1 flutter frequency from the text of §3.1 ("about 83.75 Hz") [Hz].
CASE1_FLUTTER_FREQUENCY_HZ: float = 83.75

#: Relative agreement with the paper that aerojax shows (every flutter entry
#: is reproduced within 0.04 %, every divergence entry within 0.06 %).
PAPER_RTOL: float = 1e-3


def table2(case: int, modes) -> tuple[float, float] | None:
    """The paper's (U_F, U_D) [m/s] for ``case`` and ``modes``, or None if not in Table 2."""
    modes = tuple(int(n) for n in modes)
    if case not in TABLE2_FLUTTER or modes not in TABLE2_FLUTTER[case]:
        return None
    return TABLE2_FLUTTER[case][modes], TABLE2_DIVERGENCE[case][modes]
