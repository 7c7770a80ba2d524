sim:
  filter_params: {[theta]: 0.8}
