# A bad serial line: 20% of the host's packets lost, 5% corrupted (the CRC rejects them),
# 5 ms latency with 3 ms jitter. The trajectory generator's α-β-γ bridges the gaps.
control:
  link:
    drop_probability: 0.2
    corrupt_probability: 0.05
    latency_s: 0.005
    jitter_s: 0.003
