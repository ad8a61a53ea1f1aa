"""The chapter-5 numbers printed in the text (issue 13): definitions on small hand-made tables."""

import math

import numpy as np
import pandas as pd
import pytest

from insectmodel import reference
from insectmodel.report import compare, registry
from insectmodel.simulation import printed as P


def _err():
    rows = []
    for conf, add in (("muscle_specific", 0.0), ("se_compensated", 1.0)):
        for par, lab, v in (("IM_fixed", "40 Hz", 20.0), ("IM_fixed", "60 Hz", 10.0), ("IM_phys", "pattern 2", 10.5),
                            ("IT_phys", "pattern 2", 9.0)):
            extra = 8.5 if (conf == "se_compensated" and lab == "40 Hz") else add * (0.5 if par == "IT_phys" else 1.0)
            rows.append({"animal": "H", "configuration": conf, "trial_id": f"T{lab}{par}", "paradigm": par,
                         "label": lab, "order": 1, "condition": "IT" if par == "IT_phys" else "IM",
                         "nrmsd_pct": v - extra})
    return pd.DataFrame(rows)


def test_deltas_fig_5_10_name_the_largest_condition_and_the_others():
    d = P.deltas_fig_5_10(_err(), "H").set_index("quantity")["value"]
    assert d["largest_condition"] == "IM 40 Hz"
    assert d["delta_40Hz"] == pytest.approx(8.5)
    assert d["others_max"] == pytest.approx(1.0)  # IM 60 Hz and IM pattern 2 change by 1, IT by 0.5
    with pytest.raises(ValueError, match="muscle X"):
        P.deltas_fig_5_10(_err(), "X")


def test_errors_fig_5_5_pick_the_muscle_closest_to_the_mean_and_the_printed_trials():
    t51 = pd.DataFrame({"animal": ["A", "H", "B", "Avg"], "overall_pct": [8.0, 11.0, 15.0, 11.33],
                        "IM_pct": [0, 0, 0, 0], "IT_pct": [0, 0, 0, 0]})
    d = P.errors_fig_5_5(_err(), t51, "H", 2).set_index("quantity")["value"]
    assert d["muscle"] == "H"
    assert d["IM_phys_pattern_2"] == pytest.approx(10.5) and d["IT_phys_pattern_2"] == pytest.approx(9.0)


def test_improvement_is_relative_to_the_averaged_error_and_the_literal_reading_is_beside_it():
    conf = pd.DataFrame({"configuration": ["muscle_specific", "fmax_averaged", "fmax_specific", "all_averaged"],
                         "overall_pct": [11.4, 15.8, 18.7, 18.6], "IM_pct": [10.2, 14.0, 18.0, 18.2],
                         "IT_pct": [14.1, 18.0, 19.0, 19.5]})
    d = P.configuration_improvement(conf).set_index("quantity")["value"]
    # the printed overall errors of Fig 5.6 give the printed 'about 40 %' / 'almost 30 %' only in this reading
    assert d["averaged_to_specific"] == pytest.approx((18.65 - 11.4) / 18.65)
    assert abs(d["averaged_to_specific"] - 0.40) < 0.02 and abs(d["fmax_averaged_to_specific"] - 0.28) < 0.01
    assert d["averaged_increase_over_specific"] > 0.6
    g = P.groups_fig_5_6(conf).set_index("quantity")["value"]
    assert g["fmax_averaged_minus_muscle_specific.IT"] == pytest.approx(3.9)
    assert g["all_averaged.IM"] == pytest.approx(18.2)


def test_ttest_summary_ranges_means_and_muscles_above_the_threshold():
    tt = pd.DataFrame({"animal": list("ABC") * 2, "quantity": ["filter"] * 3 + ["scaling"] * 3,
                       "n_pairs": 3, "t": 1.0, "p": [0.01, 0.2, 0.05, 0.001, 0.09, np.nan]})
    d = P.activation_ttests(tt).set_index("quantity")["value"]
    assert d["filter.p_max"] == 0.2 and d["filter.p_max_muscle"] == "B" and d["filter.p_max_others"] == 0.05
    assert d["filter.p_mean"] == pytest.approx(0.26 / 3)
    assert d["scaling.p_above_0_005"] == "B" and d["scaling.n_p_le_0_005"] == 1  # C's NaN is not a muscle


def test_power_law_sign_on_the_printed_table_4_1_is_negative():
    t = reference.table_4_1()
    d = P.k1_k2_power_law(t).set_index("quantity")["value"]
    assert d["exponent_sign"] == -1 and d["R"] < -0.9
    few = P.k1_k2_power_law(t.iloc[:2])  # two animals: no line, said so (the .test workflow has two)
    assert few["value"].isna().all() and few["note"].str.contains(">= 3 animals").all()
    tt = pd.DataFrame({"animal": ["A"], "quantity": ["filter"], "n_pairs": [1], "t": [np.nan], "p": [np.nan]})
    assert P.activation_ttests(tt).set_index("quantity").loc["filter.p_min", "note"].startswith("no finite p")


def test_every_printed_item_is_registered_and_compares_against_its_reference():
    for key in ("activation_ttests_5_3_2_2", "errors_fig_5_5", "groups_fig_5_6", "configuration_improvement",
                "deltas_fig_5_10", "power_law_fig_4_7"):
        it = registry.BY_KEY[key]
        ref = reference.item(it.reference)
        for _, path in it.keyed.ref_fields:  # every field the comparison reads exists in the reference item
            node = ref
            for part in path.split("."):
                node = node[part]
            assert compare.as_number(node) is not None or isinstance(node, str)
    assert registry.BY_KEY["power_law_fig_4_7"].evidence == "input-recovery"
    assert registry.BY_KEY["deltas_fig_5_10"].evidence == "independent"
    assert not math.isnan(reference.item("configuration_improvement")["averaged_to_specific"])
