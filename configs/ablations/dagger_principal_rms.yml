# The principal-shape DAgger of configs/ablations/dagger_no_preview_principal.yml, the network also reading each
# sensor's running RMS over the last 3 s (running_rms, agents/sensor_history.py): the road's roughness as the car
# feels it, which the expert knows (its futures are the road class's and speed's) and one step's readings do not
# tell. Offline, on the principal runs' 320 000 labels (seeds 0–3 fitted, seed 4 held out), it brings the held-out
# error from 18.0 % to 12.1 % of the expert's commands' variance (τ = 1 s: 12.5 %; docs/results/imitation_rms.md).
# `python train.py --algo dagger --env-id MRQuarterCar-v0 --config configs/ablations/dagger_principal_rms.yml --seeds 0 1 2 3 4 --run-dir runs/dagger_principal_rms_seeds`
default:
  policy: MlpPolicy
  normalize: true
  eval_episodes: 16
  n_timesteps: 64000
  n_envs: 16
  expert: {horizon: 25, replan: 1, maxiter: 20, road: scenarios, scenarios: 8, futures: principal}
  epochs: 30
  batch_size: 512
  learning_rate: 1.0e-3
  running_rms: [3.0]
  policy_kwargs:
    net_arch: {pi: [256, 256], vf: [64]}
  env_config: {}
MRQuarterCar-v0: {}
