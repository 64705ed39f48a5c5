/** @file xdmf.c  XDMF 3 index of the particle snapshots. */
#include "xdmf.h"

#include <stdio.h>

static const sd_xdmf_attr particle_attrs[] = {
    {"velocity", "Float", 8, 3}, {"density", "Float", 8, 1},
    {"pressure", "Float", 8, 1}, {"kind", "Char", 1, 1},
    {"body", "Int", 4, 1},       {"id", "Int", 8, 1}};
static const sd_xdmf_attr body_attrs[] = {{"velocity", "Float", 8, 3},
                                          {"body", "Int", 4, 1},
                                          {"radius", "Float", 8, 1}};

const sd_xdmf_layout sd_xdmf_particles = {"particles", "", particle_attrs, 6};
const sd_xdmf_layout sd_xdmf_bodies = {"bodies", "bodies/", body_attrs, 3};

int sd_xdmf_write(const char *path, const char *h5name,
                  const sd_xdmf_step *steps, int nsteps,
                  const sd_xdmf_layout *L) {
  char tmp[1100];
  snprintf(tmp, sizeof tmp, "%s.tmp", path);
  FILE *f = fopen(tmp, "w");
  if (!f)
    return -1;
  size_t nmax = 0;
  for (int k = 0; k < nsteps; k++)
    nmax = steps[k].n > nmax ? steps[k].n : nmax;
  fprintf(f,
          "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
          "  <Grid Name=\"%s\" GridType=\"Collection\" "
          "CollectionType=\"Temporal\">\n",
          L->grid);
  for (int k = 0; k < nsteps; k++) {
    const sd_xdmf_step *s = &steps[k];
    char g[32];
    snprintf(g, sizeof g, "step_%06d", s->index);
    fprintf(f, "   <Grid Name=\"%s\" GridType=\"Uniform\">\n", g);
    fprintf(f, "    <Time Value=\"%.17g\"/>\n", s->t);
    fprintf(
        f,
        "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"%zu\" "
        "NodesPerElement=\"1\">\n"
        "     <DataItem ItemType=\"HyperSlab\" Dimensions=\"%zu\" "
        "Type=\"HyperSlab\">\n"
        "      <DataItem Dimensions=\"3 1\" Format=\"XML\">0 1 %zu</DataItem>\n"
        "      <DataItem Dimensions=\"%zu\" NumberType=\"Int\" Precision=\"4\" "
        "Format=\"HDF\">%s:/connectivity</DataItem>\n"
        "     </DataItem>\n    </Topology>\n",
        s->n, s->n, s->n, nmax, h5name);
    fprintf(
        f,
        "    <Geometry GeometryType=\"XYZ\">\n     <DataItem Dimensions=\"%zu "
        "3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">%s:/%s/%s"
        "position</DataItem>\n    </Geometry>\n",
        s->n, h5name, g, L->sub);
    for (int a = 0; a < L->nattrs; a++) {
      const sd_xdmf_attr *at = &L->attrs[a];
      char dims[48];
      if (at->ncomp == 3)
        snprintf(dims, sizeof dims, "%zu 3", s->n);
      else
        snprintf(dims, sizeof dims, "%zu", s->n);
      fprintf(
          f,
          "    <Attribute Name=\"%s\" AttributeType=\"%s\" Center=\"Node\">\n"
          "     <DataItem Dimensions=\"%s\" NumberType=\"%s\" "
          "Precision=\"%d\" Format=\"HDF\">%s:/%s/%s%s</DataItem>\n"
          "    </Attribute>\n",
          at->name, at->ncomp == 3 ? "Vector" : "Scalar", dims, at->type,
          at->prec, h5name, g, L->sub, at->name);
    }
    fprintf(f, "   </Grid>\n");
  }
  fprintf(f, "  </Grid>\n </Domain>\n</Xdmf>\n");
  int bad = ferror(f);
  bad |= fclose(f) != 0;
  if (bad || rename(tmp, path) != 0)
    return -1;
  return 0;
}
