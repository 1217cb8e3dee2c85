#!/usr/bin/env bash
# Regenerates docs/configuration.md, the configuration reference, from idl/mapless_config.proto
# (its fields, types, defaults and comments). The test cli.configuration_reference_is_current
# fails when the page and the schema disagree.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
mapless_build >/dev/null
"$MAPLESS_BUILD/bin/mapless_config_doc" --desc "$MAPLESS_BUILD/idl/mapless_config.desc" --out "$MAPLESS_ROOT/docs/configuration.md"
