"""bench_whip_release's four rules: which windows each one lets the whip check touch."""

from moladis_bench.bench_whip_release import RULES, fires

FLAGS = {"both stills": [], "no still at the start": ["no_still_start"], "no still at the end": ["no_still_end", "accel_clipped"],
         "no still at either end": ["no_still_start", "no_still_end"]}


def test_each_rule_touches_the_windows_it_names():
    touched = {rule: [name for name, flags in FLAGS.items() if fires(rule, flags)] for rule in RULES}
    assert touched == {
        "none": [],
        "unanchored": ["no still at either end"],
        "open end": ["no still at the start", "no still at the end", "no still at either end"],
        "every": list(FLAGS),
    }
