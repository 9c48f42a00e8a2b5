"""Config: the schema (data), the loader (YAML with lines, ``--set``), the checks."""

from .checks import config_keys, n_nodes, resolve_node
from .loader import apply_set, load_config, parse_set, read_yaml
from .schema import Config

__all__ = ["Config", "apply_set", "config_keys", "load_config", "n_nodes", "parse_set", "read_yaml", "resolve_node"]
