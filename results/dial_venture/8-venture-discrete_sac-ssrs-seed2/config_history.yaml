- time: '2026-12-14T22:21:21'
  session: start
  overrides:
  - +variant=target_0.02
  - seed=2
  - +experiment=dial_venture
  - total_frames=10000
  - eval_every=5000
  - eval_episodes=2
  - env.eval_max_steps=2000
  - progress=False
  env_steps: 0
