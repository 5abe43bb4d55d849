"""Episode-level figures quoted in docs/agent.md ("300 test episodes"), from .episodes.json files.

``first90 FILE``: success (%) of every agent and release over the first 90 episodes (seeds
10000-10089) of a 300-episode run and over all of them, to compare with the 90-episode test.
``failures FILE AGENT``: the failed episodes of one agent (seed, target, style, chosen task).
``paired FILE AGENT_A AGENT_B [OUT.json]``: per release, the episodes that only one of the two
agents fails and that both fail, and the exact McNemar test of their paired success rates.

Usage (after ``reproduce.sh`` and the validation command of docs/agent.md)::

    python docs/results/agent/v3/episode_checks.py first90 results/v3/eval300_heights.episodes.json
    python docs/results/agent/v3/episode_checks.py failures results/flt20/val.episodes.json promp
    python docs/results/agent/v3/episode_checks.py paired results/flt20/test.episodes.json \
        promp nearest docs/results/agent/v3/flt20_test_paired.json

where ``results/flt20/test.episodes.json`` comes from the FLT-v3 test command of
``reproduce.sh`` restricted to ``--agent promp,nearest,promp_true_duration --release 0.2
--json results/flt20/test.json`` (the same episodes, so the same rows).
"""

import json
import sys
from collections import Counter, defaultdict


def first90(path: str) -> None:
    """Print the success over the first 90 and over all episodes per agent and release."""
    runs = defaultdict(list)
    for e in json.load(open(path)):
        runs[(e["agent"], e["release"])].append(e)
    for (agent, release), eps in sorted(runs.items()):
        eps.sort(key=lambda e: e["seed"])
        first = 100 * sum(e["success"] for e in eps[:90]) / min(90, len(eps))
        every = 100 * sum(e["success"] for e in eps) / len(eps)
        print(
            f"{agent:20s} {release:.1f}  first 90: {first:5.1f} %  all {len(eps)}: {every:5.1f} %"
        )


def failures(path: str, agent: str) -> None:
    """Print the failed episodes of ``agent`` and the count of their person styles."""
    bad = [e for e in json.load(open(path)) if e["agent"] == agent and not e["success"]]
    for e in sorted(bad, key=lambda e: e["seed"]):
        print(f"seed {e['seed']} release {e['release']} target {e['target']} style {e['style']} "
              f"chosen {e['chosen']}")  # fmt: skip
    print(f"{len(bad)} failures; styles {dict(Counter(e['style'] for e in bad))}")


def paired(path: str, a: str, b: str, out: str | None = None) -> None:
    """Print (and write as JSON) the paired comparison of agents ``a`` and ``b`` per release."""
    from scipy.stats import binomtest

    runs: dict = defaultdict(dict)
    for e in json.load(open(path)):
        runs[(e["agent"], e["release"])][e["seed"]] = e
    rows = []
    for release in sorted({r for _, r in runs}):
        ea, eb = runs[(a, release)], runs[(b, release)]
        if set(ea) != set(eb):
            sys.exit(f"{a} and {b} were not run on the same seeds at release {release}")

        def fails(ep: dict, s: int) -> dict:
            return {"seed": s, "target": ep["target"], "style": ep["style"], "chosen": ep["chosen"]}

        only_a = [fails(ea[s], s) for s in sorted(ea) if not ea[s]["success"] and eb[s]["success"]]
        only_b = [fails(eb[s], s) for s in sorted(ea) if ea[s]["success"] and not eb[s]["success"]]
        both = [s for s in sorted(ea) if not ea[s]["success"] and not eb[s]["success"]]
        k = len(only_a) + len(only_b)
        p = binomtest(len(only_a), k, 0.5).pvalue if k else 1.0
        rows.append({"release": release, "episodes": len(ea), "agents": [a, b],
                     f"only_{a}_fails": only_a, f"only_{b}_fails": only_b,
                     "both_fail_seeds": both, "mcnemar_exact_p": round(float(p), 4)})  # fmt: skip
        print(f"release {release}: {len(ea)} episodes, only {a} fails {len(only_a)}, only {b} "
              f"fails {len(only_b)}, both {len(both)}, exact McNemar p = {p:.3f}")  # fmt: skip
    if out:
        with open(out, "w") as f:
            json.dump({"source": path, "rows": rows}, f, indent=1)
        print(f"wrote {out}")


if __name__ == "__main__":
    if len(sys.argv) >= 3 and sys.argv[1] == "first90":
        first90(sys.argv[2])
    elif len(sys.argv) >= 4 and sys.argv[1] == "failures":
        failures(sys.argv[2], sys.argv[3])
    elif len(sys.argv) in (5, 6) and sys.argv[1] == "paired":
        paired(*sys.argv[2:])
    else:
        sys.exit(__doc__)
