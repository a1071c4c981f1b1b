"""`python -m delp ...` is the `delp` command."""

from delp.cli.main import main  # type: ignore[import-not-found, unused-ignore]  # cli/ installs as delp.cli

main()
