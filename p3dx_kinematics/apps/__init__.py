"""The command-line tools: one module per executable."""
