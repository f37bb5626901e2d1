# rl-zoo3 hyperparameters of PPO on the colavgym envs: the settings of
# `examples/train_ppo.py --direct` (its `ppo_hyperparameters(direct=True)`; a test keeps the
# two equal). See README.md beside this file.
colavgym/Formation-v0: &ppo
  n_envs: 16
  n_timesteps: !!float 1e6
  policy: "MlpPolicy"
  n_steps: 256
  batch_size: 1024
  n_epochs: 10
  learning_rate: !!float 3e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  normalize: "{'norm_obs': False, 'norm_reward': True}"
  policy_kwargs: "dict(net_arch=[128, 128], log_std_init=0.0)"

colavgym/SingleUSV-v0: *ppo
