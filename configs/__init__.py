"""The bundled run configs (YAML files), installed as the data package
``evolve.config.files``: see evolve/config/bundled.py."""
