"""`python -m vilain`: the `vilain` command."""

from vilain._cli import console

raise SystemExit(console())
