# Pictures of the evaluation, included by the top-level Makefile, which provides
# PY (the venv's python, with bpy and the junctura wheel) and the `wheel` target.
#
#   make pictures         one image per PSB model in $(PICTURES_OUT)/ (Blender headless,
#                         Workbench): the descriptor colours, our loops (green) and the cuts
#                         of one human segmentation (black), captioned with the model's score;
#                         plus loops.json, pictures.json and the scorer's category table
#   make pictures-sheet   docs/pictures/contact_sheet.png and docs/pictures/README.md: the
#                         3 best and 3 worst models of the last `make pictures`
#
# PICTURES_PSB=DIR picks the data folder; PICTURES_ARGS passes more options to scripts/pictures.py,
# e.g. PICTURES_ARGS="--categories Human Teddy --method paper".

PICTURES_PSB ?= ../shared/psb
PICTURES_OUT ?= bench-out/pictures
PICTURES_ARGS ?=

.PHONY: pictures pictures-sheet

pictures: wheel
	cargo build --release --bin junctura
	$(PY) scripts/pictures.py --psb $(PICTURES_PSB) --out $(PICTURES_OUT) $(PICTURES_ARGS)

pictures-sheet:
	$(PY) scripts/pictures.py --psb $(PICTURES_PSB) --out $(PICTURES_OUT) --sheet-only \
		--sheet docs/pictures/contact_sheet.png --sheet-md docs/pictures/README.md
