#!/bin/bash
# Transfer check of the v2 person (docs/env.md, "v2"); JSON in docs/results/agent/v2/.
exec "$(dirname "$0")/../transfer.sh" v2
