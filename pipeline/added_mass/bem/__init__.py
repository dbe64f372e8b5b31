"""The embedded BEM solver (capytaine, extra ``bem``): deep and near-surface solves."""
