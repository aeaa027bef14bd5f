# Sensor noise for `evaluate.py --env-config configs/ablations/sensor_noise.yml` (docs/learned_controllers.md):
# Gaussian noise on the six sensor entries (a_body, sws, sws_rate, v_body, a_wheel, voltage_filtered), 5 % of
# each one's standard deviation on the training roads with the passive car, and 0.01 V; the laws see it too.
observation: {noise_std: [0.09, 0.0007, 0.018, 0.0065, 1.1, 0.01]}
