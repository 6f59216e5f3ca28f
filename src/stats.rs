//! Statistics shared by all layers: errors of means from correlated series, fits.
