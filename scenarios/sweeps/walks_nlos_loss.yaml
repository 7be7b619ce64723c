# A three-factor study on floorplan A: crowd size (walks) x NLOS strength
# (radio.nlos.scale multiplies every term of the physical excess, docs/nlos-model.md)
# x the loss of peeploc's AP fit (Eq. 6: squared = the paper's maximum likelihood;
# huber down-weights large residuals), 3 replicates per point (54 runs).
#   peeploc sweep scenarios/sweeps/walks_nlos_loss.yaml -o wnl.h5 --keep-errors
#   python3 analysis/python/peeploc_sweep_plot.py wnl.h5 -o wnl.png \
#     --x crowd.walks --hue radio.nlos.scale --facet estimators.peeploc.loss
# Plotting it without --hue/--facet/--average-over is an error naming the keys
# that would be pooled (docs/sweeps.md).
name: walks_nlos_loss
base: ../paper/A.yaml
replicates: 3
estimators: [peeploc]
grid:
  crowd.walks: [4, 10, 20]
  radio.nlos.scale: [0.5, 1, 2]
  estimators.peeploc.loss: [squared, huber]
