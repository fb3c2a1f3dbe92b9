/* materials: four spheres in a 2x2 grid, each with its own glMaterialfv set (the Red Book's material.c, cut
 * down), lit by one directional light and the global ambient light. Frames 0 and 1 are the same picture: the
 * second starts from the state the first left (the last sphere's material). */
#include "two_frames.h"

static void place(float x, float y, const GLfloat *ambient, const GLfloat *diffuse, const GLfloat *specular,
                  GLfloat shininess, const GLfloat *emission)
{
    glPushMatrix();
    glTranslatef(x, y, 0.0f);
    glMaterialfv(GL_FRONT, GL_AMBIENT, ambient);
    glMaterialfv(GL_FRONT, GL_DIFFUSE, diffuse);
    glMaterialfv(GL_FRONT, GL_SPECULAR, specular);
    glMaterialfv(GL_FRONT, GL_SHININESS, &shininess);
    glMaterialfv(GL_FRONT, GL_EMISSION, emission);
    sphere(0.8f, 20, 12);
    glPopMatrix();
}

static void display(void)
{
    const GLfloat none[] = {0.0f, 0.0f, 0.0f, 1.0f}, white[] = {1.0f, 1.0f, 1.0f, 1.0f};
    const GLfloat red[] = {0.8f, 0.1f, 0.1f, 1.0f}, green_ambient[] = {0.1f, 0.4f, 0.1f, 1.0f};
    const GLfloat blue[] = {0.2f, 0.3f, 0.9f, 1.0f}, grey_specular[] = {0.5f, 0.5f, 0.5f, 1.0f};
    const GLfloat warm_emission[] = {0.3f, 0.15f, 0.0f, 1.0f}, yellow[] = {0.7f, 0.7f, 0.2f, 1.0f};
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    place(-1.0f, 1.0f, none, red, none, 0.0f, none);               /* diffuse only */
    place(1.0f, 1.0f, green_ambient, red, white, 100.0f, none);    /* ambient, diffuse, a sharp highlight */
    place(-1.0f, -1.0f, none, blue, grey_specular, 5.0f, none);    /* a broad highlight */
    place(1.0f, -1.0f, none, yellow, none, 0.0f, warm_emission);   /* emission */
    end_frame();
}

static void reshape(int w, int h)
{
    ortho(w, h, 2.0, 10.0);
}

int main(int argc, char **argv)
{
    const GLfloat light_position[] = {1.0f, 1.0f, 2.0f, 0.0f};
    const GLfloat light_diffuse[] = {1.0f, 1.0f, 1.0f, 1.0f}, model_ambient[] = {0.3f, 0.3f, 0.3f, 1.0f};
    open_window(&argc, argv, "materials", GLUT_DOUBLE | GLUT_RGB | GLUT_DEPTH);
    glEnable(GL_DEPTH_TEST);
    glLightfv(GL_LIGHT0, GL_POSITION, light_position);
    glLightfv(GL_LIGHT0, GL_DIFFUSE, light_diffuse);
    glLightfv(GL_LIGHT0, GL_SPECULAR, light_diffuse);
    glLightModelfv(GL_LIGHT_MODEL_AMBIENT, model_ambient);
    glEnable(GL_LIGHTING);
    glEnable(GL_LIGHT0);
    run(display, reshape);
    return 0;
}
