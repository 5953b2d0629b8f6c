# `make demo-quick`: the 12-photo test scene with a short splat training (a few minutes on 2 cores).
# Added after config.yaml (`--configfile config.yaml configs/demo-quick.yaml`): only these values change.
splat:
  iterations: 1000
