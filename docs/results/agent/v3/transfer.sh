#!/bin/bash
# Transfer check of the v3 person (docs/env.md, "v3"); JSON in docs/results/agent/v3/.
exec "$(dirname "$0")/../transfer.sh" v3
