"""The 49-rule tables of the self-tuning fuzzy PID: Delta k_p, Delta k_i, Delta k_d of eq (46).

Source: Liu Jinkun, *Advanced PID Control and MATLAB Simulation* (先进PID控制MATLAB仿真),
2nd ed., Publishing House of Electronics Industry, Beijing 2004, the chapter on fuzzy PID control,
"fuzzy self-tuning PID": the printed Delta K_p / Delta K_i / Delta K_d rule tables (the ones the
paper's ref. 23 and most fuzzy-PID papers reproduce). One cell differs between the book's printed
Delta K_d table and its MATLAB program (fuzzPID.m's rule list has PS at e = PM, ec = NM); the
printed table (NS) is used here.

Rows: the error e from NB to PB; columns: the error rate e_c from NB to PB (eq 45).
"""
from __future__ import annotations

TERMS: tuple[str, ...] = ("NB", "NM", "NS", "Z", "PS", "PM", "PB")

DKP_RULES: tuple[tuple[str, ...], ...] = (
    # e_c: NB    NM    NS    Z     PS    PM    PB
    ("PB", "PB", "PM", "PM", "PS", "Z", "Z"),      # e = NB
    ("PB", "PB", "PM", "PS", "PS", "Z", "NS"),     # e = NM
    ("PM", "PM", "PM", "PS", "Z", "NS", "NS"),     # e = NS
    ("PM", "PM", "PS", "Z", "NS", "NM", "NM"),     # e = Z
    ("PS", "PS", "Z", "NS", "NS", "NM", "NM"),     # e = PS
    ("PS", "Z", "NS", "NM", "NM", "NM", "NB"),     # e = PM
    ("Z", "Z", "NM", "NM", "NM", "NB", "NB"),      # e = PB
)

DKI_RULES: tuple[tuple[str, ...], ...] = (
    # e_c: NB    NM    NS    Z     PS    PM    PB
    ("NB", "NB", "NM", "NM", "NS", "Z", "Z"),      # e = NB
    ("NB", "NB", "NM", "NS", "NS", "Z", "Z"),      # e = NM
    ("NB", "NM", "NS", "NS", "Z", "PS", "PS"),     # e = NS
    ("NM", "NM", "NS", "Z", "PS", "PM", "PM"),     # e = Z
    ("NM", "NS", "Z", "PS", "PS", "PM", "PB"),     # e = PS
    ("Z", "Z", "PS", "PS", "PM", "PB", "PB"),      # e = PM
    ("Z", "Z", "PS", "PM", "PM", "PB", "PB"),      # e = PB
)

DKD_RULES: tuple[tuple[str, ...], ...] = (
    # e_c: NB    NM    NS    Z     PS    PM    PB
    ("PS", "NS", "NB", "NB", "NB", "NM", "PS"),    # e = NB
    ("PS", "NS", "NB", "NM", "NM", "NS", "Z"),     # e = NM
    ("Z", "NS", "NM", "NM", "NS", "NS", "Z"),      # e = NS
    ("Z", "NS", "NS", "NS", "NS", "NS", "Z"),      # e = Z
    ("Z", "Z", "Z", "Z", "Z", "Z", "Z"),           # e = PS
    ("PB", "NS", "PS", "PS", "PS", "PS", "PB"),    # e = PM
    ("PB", "PM", "PM", "PM", "PS", "PS", "PB"),    # e = PB
)

RULE_TABLES: dict[str, tuple[tuple[str, ...], ...]] = {
    "dkp": DKP_RULES, "dki": DKI_RULES, "dkd": DKD_RULES,
}
