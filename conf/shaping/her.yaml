# HER (hindsight experience replay) through torchrl's HERReplayBuffer; Fetch envs only.
name: her
her_ratio: 0.8          # fraction of each sampled batch whose goal is relabelled
strategy: future        # future | final | episode | random
