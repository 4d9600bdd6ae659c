# recon: filled in by its issue
