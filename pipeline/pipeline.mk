# The four stages of a site as make rules with real file dependencies (included by Makefile).
#   make pipeline [SITE=seaside] [RES=<m>] [NP=<ranks>]
#   make sweep SITE=<site> RESOLUTIONS="4 2 1"
# A site is a folder pipeline/sites/<site>/ with scene.toml (geometry, terrain, forcing, solve),
# extract.toml (extract settings only) and site.mk (SITE_RES default, SITE_INPUTS; SITE_SURFACE
# = yes for the 3-D meshes and the browser viewer, with surface.toml's settings where it has one).
SITE ?= seaside
ifeq ($(wildcard pipeline/sites/$(SITE)/site.mk),)
$(error SITE=$(SITE): no pipeline/sites/$(SITE)/site.mk (sites: $(patsubst pipeline/sites/%/site.mk,%,$(wildcard pipeline/sites/*/site.mk))))
endif
include pipeline/sites/$(SITE)/site.mk
RES ?= $(SITE_RES)
NP ?= 1
RUNUP := ./target/release/runup
SITE_DIR := pipeline/sites/$(SITE)
SCENE := $(or $(SITE_SCENE),$(SITE_DIR)/scene.toml)
RUN := runs/$(SITE)/$(RES)
# One rank: no partition stage.
PART := $(if $(filter-out 1,$(NP)),$(RUN)/partition.h5,)
RESOLUTIONS ?= 4 2 1

.PHONY: pipeline sweep

VIEW := $(if $(SITE_SURFACE),$(RUN)/view/index.html,)
SURFACE_TOML := $(wildcard $(SITE_DIR)/surface.toml)

pipeline: $(RUN)/maps/summary.json $(VIEW)
	@echo "maps of $(SITE) at $(RES) m: $(RUN)/maps/ (GeoTIFF *.tif in the DEM's CRS, PNG quicklooks, summary.json)"
	@if [ -f $(RUN)/run/gauges.csv ]; then echo "gauge series: $(RUN)/run/gauges.csv"; fi
	@if [ -n "$(VIEW)" ]; then echo "3-D view: python3 -m http.server -d $(RUN) 8000, then http://localhost:8000/view/"; fi

$(RUN)/particles.h5: $(SCENE) $(SITE_INPUTS) | build
	$(RUNUP) rasterize $(SCENE) --res $(RES) -o $(RUN)

$(RUN)/partition.h5: $(RUN)/particles.h5
	$(RUNUP) partition $< --parts $(NP) -o $@

# solve.json is the run's last file (on ranks hazard.h5 is one tile per rank).
$(RUN)/run/solve.json: $(RUN)/particles.h5 $(PART)
	$(RUNUP) solve $(SCENE) --res $(RES) --particles $(RUN)/particles.h5 -o $(RUN)/run --overwrite \
	  $(if $(PART),--ranks $(NP) --partition $(PART),)

$(RUN)/maps/summary.json: $(RUN)/run/solve.json $(SITE_DIR)/extract.toml
	$(RUNUP) extract $(RUN)/run -o $(RUN)/maps --settings $(SITE_DIR)/extract.toml

$(RUN)/surface/surfaces.json: $(RUN)/run/solve.json $(SURFACE_TOML)
	$(RUNUP) surface $(RUN)/run -o $(RUN)/surface $(if $(SURFACE_TOML),--settings $(SURFACE_TOML),)

$(RUN)/view/index.html: $(RUN)/surface/surfaces.json pipeline/viewer/index.html pipeline/viewer/viewer.js pipeline/viewer/package-lock.json
	sh pipeline/viewer/build.sh $(RUN)

# Coarse first; a level that would not fit in memory is reported and skipped (rasterize
# --dry-run refuses it before anything is built).
sweep: build
	@mkdir -p runs/$(SITE)
	@for r in $$(echo $(RESOLUTIONS) | tr ' ' '\n' | sort -gr); do \
	  if $(RUNUP) rasterize $(SCENE) --res $$r -o runs/$(SITE)/$$r --dry-run > runs/$(SITE)/dry-run-$$r.log 2>&1; then \
	    $(MAKE) --no-print-directory pipeline SITE=$(SITE) RES=$$r NP=$(NP) || exit 1; \
	  else \
	    echo "RES=$$r skipped: $$(tail -1 runs/$(SITE)/dry-run-$$r.log)"; \
	    echo "$$r" >> runs/$(SITE)/refused.txt; \
	  fi; \
	done
	$(RUNUP) sweep runs/$(SITE) --res "$(RESOLUTIONS)" -o runs/$(SITE)/sweep
