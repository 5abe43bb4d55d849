"""Episode-level figures quoted in docs/agent.md ("300 test episodes"), from .episodes.json files.

``first90 FILE``: success (%) of every agent and release over the first 90 episodes (seeds
10000-10089) of a 300-episode run and over all of them, to compare with the 90-episode test.
``failures FILE AGENT``: the failed episodes of one agent (seed, target, style, chosen task).

Usage (after ``reproduce.sh`` and the validation command of docs/agent.md)::

    python docs/results/agent/v3/episode_checks.py first90 results/v3/eval300_heights.episodes.json
    python docs/results/agent/v3/episode_checks.py failures results/flt20/val.episodes.json promp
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


if __name__ == "__main__":
    if len(sys.argv) >= 3 and sys.argv[1] == "first90":
        first90(sys.argv[2])
    elif len(sys.argv) >= 4 and sys.argv[1] == "failures":
        failures(sys.argv[2], sys.argv[3])
    else:
        sys.exit(__doc__)
