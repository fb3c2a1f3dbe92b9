/* colormaterial: glColorMaterial(GL_FRONT, GL_AMBIENT_AND_DIFFUSE) with glColor changing between three spheres
 * (the Red Book's colormat.c). The glMaterialfv calls before glEnable(GL_COLOR_MATERIAL) set a specular
 * highlight, which colour material leaves alone, and a diffuse colour, which enabling it replaces at once with
 * the current colour. The middle sphere is green in frame 0 and blue in frame 1. */
#include "two_frames.h"

static void display(void)
{
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glPushMatrix();
    glTranslatef(-1.3f, 0.0f, 0.0f);
    glColor3f(0.9f, 0.2f, 0.2f);
    sphere(0.6f, 20, 12);
    glTranslatef(1.3f, 0.0f, 0.0f);
    if (frames == 0)
        glColor3f(0.2f, 0.8f, 0.3f);
    else
        glColor3f(0.2f, 0.3f, 0.9f);
    sphere(0.6f, 20, 12);
    glTranslatef(1.3f, 0.0f, 0.0f);
    glColor4f(0.9f, 0.8f, 0.1f, 1.0f);
    sphere(0.6f, 20, 12);
    glPopMatrix();
    end_frame();
}

static void reshape(int w, int h)
{
    ortho(w, h, 2.0, 10.0);
}

int main(int argc, char **argv)
{
    const GLfloat diffuse[] = {0.5f, 0.5f, 0.5f, 1.0f}, specular[] = {1.0f, 1.0f, 1.0f, 1.0f};
    const GLfloat light_position[] = {1.0f, 1.0f, 1.0f, 0.0f};
    open_window(&argc, argv, "colormaterial", GLUT_DOUBLE | GLUT_RGB | GLUT_DEPTH);
    glShadeModel(GL_SMOOTH);
    glEnable(GL_DEPTH_TEST);
    glMaterialfv(GL_FRONT, GL_DIFFUSE, diffuse);
    glMaterialfv(GL_FRONT, GL_SPECULAR, specular);
    glMaterialf(GL_FRONT, GL_SHININESS, 25.0f);
    glLightfv(GL_LIGHT0, GL_POSITION, light_position);
    glEnable(GL_LIGHTING);
    glEnable(GL_LIGHT0);
    glColorMaterial(GL_FRONT, GL_AMBIENT_AND_DIFFUSE);
    glEnable(GL_COLOR_MATERIAL);
    run(display, reshape);
    return 0;
}
