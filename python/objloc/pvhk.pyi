from ._objloc import default_config as default_config, describe as describe, distance as distance
