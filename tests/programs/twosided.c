/* twosided: GL_LIGHT_MODEL_TWO_SIDE on an open surface, a half cylinder made of one GL_QUAD_STRIP, tilted and
 * turned so that both its outside (front faces: counter-clockwise as seen from outside, normals outward) and
 * its inside (back faces, lit with the negated normal and the back material) are in view. Turned by 120
 * degrees in frame 0 and 240 in frame 1. */
#include "two_frames.h"
static float turn = 120.0f;

/* The half cylinder x = cos t, z = sin t for t in [0, pi], y in [-1, 1]: bottom then top vertex of each
 * edge, so each quad winds counter-clockwise seen from outside. */
static void half_cylinder(int slices)
{
    glBegin(GL_QUAD_STRIP);
    for (int j = 0; j <= slices; ++j) {
        float t = PI * (float)j / slices, x = cosf(t), z = sinf(t);
        glNormal3f(x, 0.0f, z);
        glVertex3f(x, -1.0f, z);
        glVertex3f(x, 1.0f, z);
    }
    glEnd();
}

static void display(void)
{
    const GLfloat front_diffuse[] = {0.9f, 0.5f, 0.2f, 1.0f}, back_diffuse[] = {0.2f, 0.5f, 0.9f, 1.0f};
    const GLfloat front_specular[] = {0.6f, 0.6f, 0.6f, 1.0f};
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glMaterialfv(GL_FRONT, GL_DIFFUSE, front_diffuse);
    glMaterialfv(GL_FRONT, GL_SPECULAR, front_specular);
    glMaterialf(GL_FRONT, GL_SHININESS, 20.0f);
    glMaterialfv(GL_BACK, GL_DIFFUSE, back_diffuse);
    glPushMatrix();
    glRotatef(25.0f, 1.0f, 0.0f, 0.0f);
    glRotatef(turn, 0.0f, 1.0f, 0.0f);
    half_cylinder(24);
    glPopMatrix();
    end_frame();
    turn += 120.0f;
}

static void reshape(int w, int h)
{
    ortho(w, h, 1.6, 10.0);
}

int main(int argc, char **argv)
{
    const GLfloat light_position[] = {0.5f, 1.0f, 1.0f, 0.0f};
    open_window(&argc, argv, "twosided", GLUT_DOUBLE | GLUT_RGB | GLUT_DEPTH);
    glEnable(GL_DEPTH_TEST);
    glLightfv(GL_LIGHT0, GL_POSITION, light_position);
    glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_TRUE);
    glEnable(GL_LIGHTING);
    glEnable(GL_LIGHT0);
    run(display, reshape);
    return 0;
}
