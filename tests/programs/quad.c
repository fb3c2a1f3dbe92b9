/* quad: one lit square of 4 x 4 quads under a positional light, without depth testing, so that no pixel of it
 * is covered twice and litmus can judge its frames' pixels as well as its vertices (the depth test, which the
 * five lighting programs enable, keeps their pixels from being judged). The light moves from the left in
 * frame 0 to the right in frame 1. */
#include "two_frames.h"
static float light_x = -0.8f;

/* The square [-1, 1]^2 in the plane z = 0, facing +z, as one GL_QUADS of n x n cells. */
static void square(int n)
{
    glBegin(GL_QUADS);
    glNormal3f(0.0f, 0.0f, 1.0f);
    for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
            float x0 = -1.0f + 2.0f * i / n, x1 = -1.0f + 2.0f * (i + 1) / n;
            float y0 = -1.0f + 2.0f * j / n, y1 = -1.0f + 2.0f * (j + 1) / n;
            glVertex3f(x0, y0, 0.0f);
            glVertex3f(x1, y0, 0.0f);
            glVertex3f(x1, y1, 0.0f);
            glVertex3f(x0, y1, 0.0f);
        }
    }
    glEnd();
}

static void display(void)
{
    const GLfloat light_position[] = {light_x, 0.3f, 1.2f, 1.0f};
    glClear(GL_COLOR_BUFFER_BIT);
    glLightfv(GL_LIGHT0, GL_POSITION, light_position);
    square(4);
    end_frame();
    light_x = 0.8f;
}

static void reshape(int w, int h)
{
    ortho(w, h, 1.2, 5.0);
}

int main(int argc, char **argv)
{
    const GLfloat diffuse[] = {0.8f, 0.6f, 0.3f, 1.0f}, specular[] = {0.5f, 0.5f, 0.5f, 1.0f};
    open_window(&argc, argv, "quad", GLUT_DOUBLE | GLUT_RGB);
    glShadeModel(GL_SMOOTH);
    glMaterialfv(GL_FRONT, GL_DIFFUSE, diffuse);
    glMaterialfv(GL_FRONT, GL_SPECULAR, specular);
    glMaterialf(GL_FRONT, GL_SHININESS, 10.0f);
    glEnable(GL_LIGHTING);
    glEnable(GL_LIGHT0);
    run(display, reshape);
    return 0;
}
