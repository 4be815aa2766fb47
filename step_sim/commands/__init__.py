"""CLI subcommands; each module exposes ``register(subparsers)``. Parsed only here."""
