"""Networks that predict curve parameters ``P`` (and the VAE baseline), one module per model kind.

* :mod:`.config` -- every model kind's configuration (torch-free: the command line reads its defaults);
* :mod:`.blocks` -- the shared encoder blocks; :mod:`.checkpoint` -- checkpoint I/O;
  :mod:`.base` -- what the one training loop hands a model;
* :mod:`.recon` -- image -> curves (representation learning);
* :mod:`.vae` -- the pixel baseline;
* :mod:`.transfer` -- one-shot style transfer (disentangled encoder + character classifier);
* :mod:`.latent` -- one-shot style transfer in the latent space (retrieval + a learned correction);
* :mod:`.inference` -- what the models are asked: encode, refine, recognise, transfer a style.

Import from the submodules; this package imports nothing, so that reading a config costs no torch.
"""
