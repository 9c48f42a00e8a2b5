"""CLI commands for batch jobs in CI (``rfbi merge``, ``rfbi check``)."""
