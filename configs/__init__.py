"""The shipped YAML files (hyperparameters, the evaluation suite, tuned baselines), installed as the package
``mr_suspension_configs`` so an installed copy finds them; see ``agents.config_files``."""
