# Standard data compiled into the engine (looked up with persona::resource()).
persona_embed_resources(persona_resources_data FILES
  README.md
  masks/standard_mask.obj masks/standard_mask.json)
