sim:
  filter: paper
  filter_params: {reading: 0}
control:
  link: {baud: 9600, drop_probability: 0.1}
