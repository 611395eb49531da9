#!/usr/bin/env bash
# The tree is formatted with its .clang-format: every C++ file git knows, unchanged by clang-format.
set -euo pipefail
cd "$1"
files=$(git ls-files '*.cpp' '*.hpp' 2>/dev/null || find cpp apps tests bench examples -name '*.[ch]pp')
clang-format --dry-run -Werror $files
echo "format_test: $(echo "$files" | wc -w) files formatted"
