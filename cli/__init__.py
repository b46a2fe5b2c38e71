"""The `coto` command line: one module per command group; main.py only assembles them."""
